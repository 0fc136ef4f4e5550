// The homography-sequences dataset: image sequences with ground-truth
// homographies from disk, in the two layouts of the field:
//  - Oxford/VGG (K. Mikolajczyk et al., "A comparison of affine region
//    detectors", IJCV 65, 2005; graf, wall, boat, bark, bikes, trees, leuven,
//    ubc): <root>/<seq>/img1.(ppm|pgm|png|jpg) ... img6, H1to2p ... H1to6p;
//  - HPatches sequences (V. Balntas et al., "HPatches: a benchmark and
//    evaluation of handcrafted and learned local descriptors", CVPR 2017):
//    <root>/<i_|v_name>/1.ppm ... 6.ppm, H_1_2 ... H_1_6.
// H files are 3x3 row-major text mapping image 1 to image k. Each sequence is
// one item: image 1 and its pairs 1->k (k = 2..6, every image present), whose
// records carry k as the level, so repeatability and matching come out as
// curves over the sequence index (the figures of Mikolajczyk et al. 2005).
// A sequence needs image 1; every other image present needs its H file and
// every H file its image (one error line naming the file otherwise).
// HPatches caveats (README: Sequences from disk):
//  - illumination sequences (i_*) have identity homographies: when an i_
//    sequence has no H file for an image, the identity is used and the record
//    says so ("homography": "identity (...)"); H files present are read;
//  - large images may be downscaled (max_side): image k of scale s_k (its new
//    size over its old, per axis, as cv::resize with INTER_AREA makes it) and
//    pixel centres kept aligned, x' = s (x + 0.5) - 0.5, so the homography
//    becomes H' = S_k H S_1^-1 with S = [[sx, 0, (sx-1)/2], [0, sy, (sy-1)/2], [0, 0, 1]].
#include <dirent.h>
#include <sys/stat.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <set>

#include "datasets/images2d.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/input_files.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"
#include "harness/core/util.hpp"

namespace fb {
namespace {

enum class Layout { Auto, Oxford, HPatches };
enum class Split { All, Illumination, Viewpoint };

struct SequenceOptions {
  std::string root;  // the directory holding one folder per sequence
  Layout layout = Layout::Auto;
  Split split = Split::All;
  std::string sequences;  // comma-separated; empty: every folder under root
  std::string exclude;    // comma-separated, left out
  int max_side = 0;       // downscale so the longer side is at most this (0: never)
};

const ParamBinding<SequenceOptions>& sequence_params() {
  using O = SequenceOptions;
  static const auto b =
      ParamBinding<O>()
          .text("root", &O::root, "directory with one folder per sequence (relative: to the suite file's folder)")
          .choice("layout", &O::layout,
                  EnumTable<Layout>{{"auto", Layout::Auto}, {"oxford", Layout::Oxford}, {"hpatches", Layout::HPatches}},
                  "oxford: img1.ppm.., H1to2p..; hpatches: 1.ppm.., H_1_2..; auto: per sequence, by its files")
          .choice("split", &O::split,
                  EnumTable<Split>{{"all", Split::All}, {"i", Split::Illumination}, {"v", Split::Viewpoint}},
                  "HPatches split: i keeps the i_* (illumination) sequences, v the v_* (viewpoint) ones")
          .text("sequences", &O::sequences, "comma-separated sequence folders to read (empty: every folder under root)")
          .text("exclude", &O::exclude, "comma-separated sequence folders to leave out")
          .integer("max_side", &O::max_side, 0, 16384,
                   "downscale (INTER_AREA) so the longer side is at most this, homographies adapted (0: never)");
  return b;
}

bool is_file(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
bool is_dir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// The first of <stem>.<ext> that exists, or "".
std::string find_image(const std::string& dir, const std::string& stem) {
  for (const char* ext : {"ppm", "pgm", "png", "jpg", "jpeg"}) {
    const std::string p = dir + "/" + stem + "." + ext;
    if (is_file(p)) return p;
  }
  return "";
}

struct SequenceFiles {
  std::string name, dir;
  Layout layout = Layout::Oxford;
  std::string image1;
  struct View {
    int k;
    std::string image, H;  // H empty: identity (an illumination sequence without H file)
  };
  std::vector<View> views;
};

std::string image_stem(Layout l, int k) { return l == Layout::Oxford ? "img" + std::to_string(k) : std::to_string(k); }
std::string h_name(Layout l, int k) {
  return l == Layout::Oxford ? "H1to" + std::to_string(k) + "p" : "H_1_" + std::to_string(k);
}
bool illumination(const std::string& name) { return name.rfind("i_", 0) == 0; }

SequenceFiles scan_sequence(const std::string& root, const std::string& name, Layout want) {
  SequenceFiles s;
  s.name = name;
  s.dir = root + "/" + name;
  if (!is_dir(s.dir)) throw InputError(s.dir, "sequence folder not found");
  const std::string ox = find_image(s.dir, "img1"), hp = find_image(s.dir, "1");
  if (want == Layout::Auto) {
    if (!ox.empty()) s.layout = Layout::Oxford;
    else if (!hp.empty()) s.layout = Layout::HPatches;
    else throw InputError(s.dir, "no first image: neither img1.(ppm|pgm|png|jpg) (Oxford) nor 1.ppm (HPatches)");
  } else {
    s.layout = want;
  }
  s.image1 = s.layout == Layout::Oxford ? ox : hp;
  if (s.image1.empty())
    throw InputError(s.dir + "/" + image_stem(s.layout, 1) + ".ppm",
                     "first image of the sequence not found (nor .pgm, .png, .jpg)");
  for (int k = 2; k <= 6; ++k) {
    const std::string img = find_image(s.dir, image_stem(s.layout, k));
    const std::string H = s.dir + "/" + h_name(s.layout, k);
    const bool has_h = is_file(H);
    if (img.empty() && !has_h) continue;
    if (img.empty())
      throw InputError(H, "homography without its image " + image_stem(s.layout, k) + ".(ppm|pgm|png|jpg) in " + s.dir);
    if (!has_h && !illumination(name))
      throw InputError(H, "homography file not found (image " + img + " has no ground truth)");
    s.views.push_back({k, img, has_h ? H : std::string()});
  }
  if (s.views.empty())
    throw InputError(s.dir, "sequence has only its first image (expected " + image_stem(s.layout, 2) + " ... " +
                                image_stem(s.layout, 6) + " with " + h_name(s.layout, 2) + " ...)");
  return s;
}

// S of the half-pixel-aligned scaling from `from` to `to` (see the file comment).
cv::Matx33d scaling(cv::Size from, cv::Size to) {
  const double sx = static_cast<double>(to.width) / from.width, sy = static_cast<double>(to.height) / from.height;
  return cv::Matx33d(sx, 0, (sx - 1) / 2, 0, sy, (sy - 1) / 2, 0, 0, 1);
}

class HomographySequences final : public ImageDataset {
 public:
  explicit HomographySequences(SequenceOptions o) : o_(std::move(o)) {
    const std::string& root = o_.root;
    if (!is_dir(root)) throw InputError(root, "dataset root folder not found (homography-sequences.root)");
    std::vector<std::string> names = split_list(o_.sequences);
    if (names.empty()) {
      DIR* d = ::opendir(root.c_str());
      if (!d) throw InputError(root, "cannot list the dataset root folder");
      while (const dirent* e = ::readdir(d)) {
        const std::string n = e->d_name;
        if (!n.empty() && n[0] != '.' && is_dir(root + "/" + n)) names.push_back(n);
      }
      ::closedir(d);
      std::sort(names.begin(), names.end());
    }
    const std::vector<std::string> ex = split_list(o_.exclude);
    const std::set<std::string> excluded(ex.begin(), ex.end());
    for (const auto& n : names) {
      if (excluded.count(n)) continue;
      if (o_.split == Split::Illumination && n.rfind("i_", 0) != 0) continue;
      if (o_.split == Split::Viewpoint && n.rfind("v_", 0) != 0) continue;
      seqs_.push_back(scan_sequence(root, n, o_.layout));
    }
    if (seqs_.empty())
      throw InputError(root, "no sequence selected (" + std::to_string(names.size()) +
                                 " folder(s) before split/exclude; split " +
                                 std::string(o_.split == Split::All            ? "all"
                                             : o_.split == Split::Illumination ? "i"
                                                                               : "v") +
                                 ")");
  }

  void check() const override {
    for (const auto& s : seqs_) {
      auto check_one = [&](const std::string& p) {
        const ImageHeader h = check_image_file(p);
        check_image_size(p, cv::Size(h.width, h.height), o_.max_side);
      };
      check_one(s.image1);
      for (const auto& v : s.views) {
        check_one(v.image);
        if (!v.H.empty()) read_homography(v.H);
      }
    }
  }
  size_t count() const override { return seqs_.size(); }
  size_t pairs_per_item() const override {
    size_t n = 0;
    for (const auto& s : seqs_) n = std::max(n, s.views.size());
    return n;
  }
  size_t real_pair_count() const override {
    size_t n = 0;
    for (const auto& s : seqs_) n += s.views.size();
    return n;
  }
  Footprint footprint() const override {
    Footprint f;
    if (o_.max_side > 0) f.image_pixels = static_cast<double>(o_.max_side) * o_.max_side;
    f.bytes = static_cast<double>(seqs_.size()) * f.image_pixels * 3;
    return f;
  }

  std::vector<ImageItem> load(std::uint64_t) const override {
    note_input_root("homography-sequences", o_.root);
    std::vector<ImageItem> out;
    for (const auto& s : seqs_) {
      ImageItem item;
      item.id = s.name;
      item.path = s.image1;
      cv::Size size1;
      item.image = read_scaled(s.image1, &size1);
      for (const auto& v : s.views) {
        ImagePairGT g;
        g.id = image_stem(s.layout, v.k);
        g.index = v.k;
        g.path = v.image;
        cv::Size size_k;
        g.image = read_scaled(v.image, &size_k);
        if (v.H.empty()) {
          g.H = cv::Matx33d::eye();
          g.note = "identity (HPatches illumination sequence without " + h_name(s.layout, v.k) + ")";
        } else {
          g.H = read_homography(v.H);
        }
        if (size1 != item.image.size() || size_k != g.image.size()) {
          g.H = scaling(size_k, g.image.size()) * g.H * scaling(size1, item.image.size()).inv();
          g.H *= 1.0 / g.H(2, 2);
          g.note += std::string(g.note.empty() ? "" : "; ") + "adapted to max_side " + std::to_string(o_.max_side) +
                    ": S_k H S_1^-1";
        }
        item.pairs.push_back(std::move(g));
      }
      out.push_back(std::move(item));
    }
    return out;
  }

 private:
  cv::Mat read_scaled(const std::string& p, cv::Size* original) const {
    cv::Mat img = read_image(p);
    check_image_size(p, img.size(), o_.max_side);
    *original = img.size();
    const cv::Size s = scaled_size(img.size(), o_.max_side);
    if (s != img.size()) cv::resize(img, img, s, 0, 0, cv::INTER_AREA);
    return img;
  }
  SequenceOptions o_;
  std::vector<SequenceFiles> seqs_;
};

}  // namespace

void register_sequence_datasets(Registry& r) {
  ComponentInfo i;
  i.name = "homography-sequences";
  i.doc = "Oxford/VGG (img1..6, H1to2p..) and HPatches (1..6.ppm, H_1_2..) sequences from disk: pairs 1->k";
  i.origin = "disk";
  i.params = sequence_params().schema();
  // Resolved against the suite file's folder by the suite parser (harness/app/suite.cpp).
  i.extra["paths_relative_to_suite"] = {"root"};
  i.extra["required_params"] = {"root"};
  i.check = [](const ParamSet& p, const std::string& path) {
    if (p.get_string("root").empty()) throw InputError(path + ".root", "no dataset root given");
  };
  r.add<ImageDataset>(i, [](const ParamSet& p) {
    return std::make_unique<HomographySequences>(sequence_params().decode(p));
  });
}

}  // namespace fb
