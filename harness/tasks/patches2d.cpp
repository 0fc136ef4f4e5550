// The patches2d task: descriptors on HPatches patches (Balntas et al., CVPR
// 2017), with the three tasks of hpatches-benchmark (python/utils/tasks.py):
// verification, matching and retrieval, one record per (descriptor, split,
// jitter level). The patches come from hpatches-release on disk (option
// "root") or are cut by featbench around the keypoints of a detector on its
// own images, under the exact homographies of 5-level transforms
// (datasets/patches2d.hpp). Every descriptor runs on the given patches: the
// patch centre is the keypoint, with size 65 / 5.303 (the keypoint size of
// hpatches-benchmark's extract_opencv_sift.py) and angle 0 (the patches are
// already oriented), on the patch padded by reflection (option "pad") so
// that descriptors with a border margin (ORB, BRISK) can describe it.
// Metric definitions: harness/metrics/patches.hpp; README "HPatches patches".
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "datasets/hpatches_tasks.hpp"
#include "datasets/patches2d.hpp"
#include "descriptors/descriptor2d.hpp"
#include "harness/core/input_files.hpp"
#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"
#include "harness/metrics/metric_decl.hpp"
#include "harness/metrics/patches.hpp"
#include "harness/metrics/ranking.hpp"
#include "harness/tasks/pairs2d.hpp"

namespace fb {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kStacks = 1 + 3 * kPatchTargets;  // ref, e1..e5, h1..h5, t1..t5

enum class Splits { ByType, Full, I, V };

struct PatchOptions {
  std::string root;  // hpatches-release; empty: synthetic patches from "dataset" + "transforms"
  Splits splits = Splits::ByType;
  std::string split;        // a hpatches-benchmark split (a, b, c, illum, view, full); replaces "splits"
  std::string splits_file;  // its splits.json; empty: <tasks_dir>/splits/splits.json, else the embedded lists
  std::string tasks_dir;    // hpatches-benchmark's tasks/ folder: pairs and queries from its CSVs
  double magnification = 5.0;
  int max_patches = 200;
  int verification_pairs = 20000;
  int retrieval_queries = 1000;
  int retrieval_distractors = 20000;
  int pad = 32;
};

const ParamBinding<PatchOptions>& patches2d_params() {
  using O = PatchOptions;
  static const auto b =
      ParamBinding<O>()
          .text("root", &O::root,
                "hpatches-release folder (<seq>/ref.png, e1..e5, h1..h5, t1..t5), absolute or relative to the suite "
                "file; empty: patches cut from \"dataset\" under \"transforms\"")
          .choice("splits", &O::splits,
                  EnumTable<Splits>{{"by-type", Splits::ByType},
                                    {"full", Splits::Full},
                                    {"i", Splits::I},
                                    {"v", Splits::V}},
                  "by-type: one case per i_ (illumination) and v_ (viewpoint) sequences; full: all sequences in one "
                  "case; i / v: that type only (ignored when \"split\" is given)")
          .text("split", &O::split,
                "one hpatches-benchmark split (a, b, c, illum, view, full, or a name of \"splits_file\"): the case's "
                "sequences are its test list; empty: \"splits\" decides")
          .text("splits_file", &O::splits_file,
                "hpatches-benchmark splits.json (absolute or relative to the suite file); empty: "
                "<tasks_dir>/splits/splits.json where it exists, else the lists featbench embeds (hpatches-benchmark "
                "e0c993c)")
          .text("tasks_dir", &O::tasks_dir,
                "hpatches-benchmark's tasks folder (verif_pos/neg_intra/neg_inter_split-X.csv, "
                "retr_queries/distractors_split-X.csv; absolute or relative to the suite file): verification pairs "
                "and retrieval queries exactly as listed for \"split\"; empty: drawn by featbench as tasks.py's "
                "gen_verif / gen_retrieval")
          .number("magnification", &O::magnification, 1.0, 20.0,
                  "synthetic: patch half side = magnification * keypoint size / 2 (HPatches: scale x 5)")
          .integer("max_patches", &O::max_patches, 2, 100000, "synthetic: patches per sequence (strongest keypoints)")
          .integer("verification_pairs", &O::verification_pairs, 10, 10000000,
                   "positive pairs drawn per split (as many intra and inter negatives; HPatches: 1e6)")
          .integer("retrieval_queries", &O::retrieval_queries, 1, 1000000, "queries drawn per split (HPatches: 5000)")
          .integer("retrieval_distractors", &O::retrieval_distractors, 0, 10000000,
                   "distractor pool drawn per split (HPatches: 20000)")
          .integer("pad", &O::pad, 0, 256, "reflection padding around each patch before describing (px)");
  return b;
}

// FNV-1a: a seed from a name, so that a sequence's jitter and a split's draws
// do not depend on the order of the suite's transforms.
std::uint64_t name_hash(const std::string& n) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : n) h = (h ^ c) * 1099511628211ull;
  return h;
}
int below(std::uint64_t& s, int n) { return static_cast<int>(splitmix64(s) % static_cast<std::uint64_t>(n)); }

// One descriptor on one stack: rows[i] of patch i, ok[i] whether described.
struct StackDescription {
  cv::Mat rows;
  std::vector<char> ok;
  std::vector<double> wall, cpu;
  ChildTiming res;  // the calls' page faults and peak-memory growth
  std::string error;
};

StackDescription describe_stack(const Descriptor2D& d, const cv::Mat& stack, int pad, int reps) {
  StackDescription out;
  const int n = stack.rows / kPatchSide, tile = kPatchSide + 2 * pad;
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))));
  const int rows = (n + cols - 1) / cols;
  cv::Mat mosaic(rows * tile, cols * tile, CV_8UC1, cv::Scalar(0));
  std::vector<cv::KeyPoint> kps;
  const float c = static_cast<float>((kPatchSide - 1) / 2 + pad);
  for (int i = 0; i < n; ++i) {
    const int x0 = (i % cols) * tile, y0 = (i / cols) * tile;
    cv::Mat dst = mosaic(cv::Rect(x0, y0, tile, tile));
    cv::copyMakeBorder(PatchSequence::patch(stack, i), dst, pad, pad, pad, pad, cv::BORDER_REFLECT_101);
    kps.emplace_back(cv::Point2f(x0 + c, y0 + c), static_cast<float>(kPatchSide / 5.303), 0.0f, 1.0f, 0, i);
  }
  const Described r = timed_repetitions(reps, out.wall, out.cpu, &out.res, [&] { return d.compute(mosaic, kps); });
  out.ok.assign(n, 0);
  out.rows = cv::Mat::zeros(n, r.descriptors.cols, r.descriptors.type());
  // Kept keypoints are in order: find each by its tile.
  for (size_t k = 0; k < r.keypoints.size(); ++k) {
    const int i = static_cast<int>(r.keypoints[k].pt.y / tile) * cols + static_cast<int>(r.keypoints[k].pt.x / tile);
    if (i < 0 || i >= n) continue;
    out.ok[i] = 1;
    r.descriptors.row(static_cast<int>(k)).copyTo(out.rows.row(i));
  }
  return out;
}

// Distances of every row of a to every row of b (inf where one is not described).
cv::Mat distances(const StackDescription& a, const StackDescription& b, DistanceType t) {
  cv::Mat d;
  if (t == DistanceType::Hamming) {
    cv::batchDistance(a.rows, b.rows, d, CV_32S, cv::noArray(), cv::NORM_HAMMING);
  } else {
    cv::batchDistance(a.rows, b.rows, d, CV_32F, cv::noArray(), cv::NORM_L2);
  }
  cv::Mat out;
  d.convertTo(out, CV_64F);
  for (int i = 0; i < out.rows; ++i)
    for (int j = 0; j < out.cols; ++j)
      if (!a.ok[i] || !b.ok[j]) out.at<double>(i, j) = kInf;
  return out;
}

double pair_distance(const StackDescription& a, int i, const StackDescription& b, int j, DistanceType t) {
  if (!a.ok[i] || !b.ok[j]) return kInf;
  return cv::norm(a.rows.row(i), b.rows.row(j), t == DistanceType::Hamming ? cv::NORM_HAMMING : cv::NORM_L2);
}

// The stack index of image `image` (0 ref, 1..5) of jitter j.
int stack_index(PatchJitter j, int image) {
  return image == 0 ? 0 : 1 + static_cast<int>(j) * kPatchTargets + image - 1;
}

// What the tasks keep of a sequence once it is described: its name, its
// patch count and the standard deviation of each reference patch.
struct SeqMeta {
  std::string name;
  int count = 0;
  std::vector<double> ref_std;
};

struct VerifPair {
  int s1, t1, i1, s2, t2, i2;
};
// Drawn as hpatches-benchmark's gen_verif: a sequence, two distinct patch
// indices, two distinct image ids of 0..4; positives (s,t1,i1)-(s,t2,i1),
// intra negatives (s,t1,i1)-(s,t2,i2), inter negatives (s,t1,i1)-(s',t2,i'),
// s' another sequence of the split (tasks.py lets s' = s; featbench does not,
// so an inter negative is never the patch itself).
struct VerifSet {
  std::vector<VerifPair> pos, intra, inter;
};
VerifSet draw_verification(const std::vector<SeqMeta>& seqs, const std::vector<int>& split, int n, std::uint64_t seed) {
  VerifSet v;
  std::vector<int> usable;
  for (int q : split)
    if (seqs[q].count >= 2) usable.push_back(q);
  if (usable.empty()) return v;
  std::uint64_t s = seed;
  for (int k = 0; k < n; ++k) {
    const int q = usable[below(s, static_cast<int>(usable.size()))], nq = seqs[q].count;
    const int i1 = below(s, nq);
    int i2 = below(s, nq - 1);
    if (i2 >= i1) ++i2;
    const int t1 = below(s, 5);
    int t2 = below(s, 4);
    if (t2 >= t1) ++t2;
    v.pos.push_back({q, t1, i1, q, t2, i1});
    v.intra.push_back({q, t1, i1, q, t2, i2});
    if (split.size() >= 2) {
      int r = below(s, static_cast<int>(split.size()) - 1);
      const int self = static_cast<int>(std::find(split.begin(), split.end(), q) - split.begin());
      if (r >= self) ++r;
      const int q2 = split[r];
      v.inter.push_back({q, t1, i1, q2, t2, below(s, seqs[q2].count)});
    }
  }
  return v;
}

double patch_std(const cv::Mat& stack, int i) {
  cv::Scalar m, sd;
  cv::meanStdDev(PatchSequence::patch(stack, i), m, sd);
  return sd[0];
}

// As gen_retrieval: queries and distractors are reference patches with std
// > 10 drawn at random (4x / 10x as many draws as wanted), without
// duplicates, the distractors excluding the queries.
struct RetrievalSet {
  std::vector<std::pair<int, int>> queries, distractors;
};
RetrievalSet draw_retrieval(const std::vector<SeqMeta>& seqs, const std::vector<int>& split, int nq, int nd,
                            std::uint64_t seed) {
  RetrievalSet r;
  if (split.empty()) return r;
  std::uint64_t s = seed;
  std::set<std::pair<int, int>> taken;
  auto draw = [&](int want, int tries, std::vector<std::pair<int, int>>& out) {
    for (int k = 0; k < tries && static_cast<int>(out.size()) < want; ++k) {
      const int q = split[below(s, static_cast<int>(split.size()))];
      if (seqs[q].count == 0) continue;
      const std::pair<int, int> e{q, below(s, seqs[q].count)};
      if (taken.count(e) || seqs[q].ref_std[e.second] <= 10) continue;
      taken.insert(e);
      out.push_back(e);
    }
  };
  draw(nq, 4 * nq, r.queries);
  draw(nd, 10 * nd, r.distractors);
  return r;
}

struct SplitCase {
  std::string name;  // "i", "v", "full"
  std::vector<int> seqs;
};

class Plan final : public TaskPlan {
 public:
  std::string label;
  PatchOptions opt;
  std::vector<ComponentRef> descriptors;
  ComponentRef detector;
  bool synthetic = false;
  PairSource src;  // synthetic only
  const Registry* reg = nullptr;

  // At most: by-type drops a type without sequences.
  size_t case_count() const override {
    const size_t splits = opt.splits == Splits::ByType && opt.split.empty() ? 2 : 1;
    return descriptors.size() * splits * kPatchJitters.size();
  }
  void check_data() const override {
    if (synthetic) {
      src.dataset->check();
    } else if (!opt.root.empty()) {
      list_hpatches_sequences(opt.root);  // the files are checked as they are read
    }
    if (!opt.split.empty()) named_split();
    if (!opt.tasks_dir.empty())
      for (const char* k : kTaskFiles) {
        const std::string f = hpatches_task_file(opt.tasks_dir, k, opt.split);
        if (!std::ifstream(f).good()) throw InputError(f, "missing hpatches-benchmark task file");
      }
  }

  static constexpr const char* kTaskFiles[] = {"verif_pos", "verif_neg_intra", "verif_neg_inter", "retr_queries",
                                               "retr_distractors"};
  // The split of option "split": splits_file, else the tasks folder's
  // splits/splits.json, else the lists featbench embeds.
  HPatchesSplit named_split() const {
    if (!opt.splits_file.empty()) return read_hpatches_split(opt.splits_file, opt.split);
    const std::string in_tasks = opt.tasks_dir + "/splits/splits.json";
    if (!opt.tasks_dir.empty() && std::ifstream(in_tasks).good()) return read_hpatches_split(in_tasks, opt.split);
    return builtin_hpatches_split(opt.split);
  }

  // The synthetic sequences, cut from the dataset's images.
  std::vector<PatchSequence> cut_sequences(const RunSettings& s, Progress& progress) const {
    const PairSet set = build_pairs(src, s, progress);
    const std::unique_ptr<Detector2D> det = reg->create<Detector2D>(detector);
    std::vector<PatchSequence> out;
    for (size_t item = 0; item < set.items.size(); ++item) {
      const Detection d = run_detector(*det, set.gray_a[item], 1, detector.name, set.source(item));
      if (!d.error.empty()) throw std::runtime_error("detector " + detector.name + ": " + d.error);
      const std::vector<PatchFrame> frames =
          select_patch_frames(d.kps, set.gray_a[item].size(), opt.magnification, opt.max_patches);
      if (frames.size() < 2) continue;
      for (size_t t = 0; t < src.transforms.size(); ++t) {
        std::vector<PatchView> views;
        bool identity = true;
        for (const ImagePair& p : set.pairs)
          if (p.item == static_cast<int>(item) && p.transform == static_cast<int>(t)) {
            if (!p.error.empty()) throw std::runtime_error(set.items[item].id + "/" + p.id + ": " + p.error);
            views.push_back({p.gray_b, p.H});
            identity = identity && cv::norm(cv::Mat(p.H), cv::Mat(cv::Matx33d::eye()), cv::NORM_INF) < 1e-12;
          }
        const std::string name =
            std::string(identity ? "i_" : "v_") + set.items[item].id + "-" + component_label(src.transforms[t].ref);
        out.push_back(cut_sequence(name, set.gray_a[item], views, frames, s.seed * 1000003u + name_hash(name)));
      }
    }
    if (out.empty()) throw std::runtime_error("no synthetic sequence: fewer than 2 patch frames on every image");
    // By name, as the sequence folders on disk.
    std::sort(out.begin(), out.end(), [](const PatchSequence& a, const PatchSequence& b) { return a.name < b.name; });
    return out;
  }

  std::vector<json> run(const RunSettings& s, Progress& progress) override {
    // The sequences: cut here (synthetic, small) or read one at a time from
    // disk, described by every descriptor and dropped (hpatches-release
    // decodes to several GB).
    std::vector<PatchSequence> cut;
    std::vector<std::string> names;
    if (synthetic) {
      cut = cut_sequences(s, progress);
      for (const PatchSequence& q : cut) names.push_back(q.name);
    } else {
      note_input_root("hpatches-release", opt.root);
      names = list_hpatches_sequences(opt.root);
    }
    std::vector<SeqMeta> seqs(names.size());
    std::vector<SplitCase> splits;
    auto add_split = [&](const std::string& name, char type) {
      SplitCase c{name, {}};
      for (size_t q = 0; q < names.size(); ++q)
        if (type == 0 || names[q][0] == type) c.seqs.push_back(static_cast<int>(q));
      splits.push_back(std::move(c));
    };
    HPatchesSplit named;
    if (!opt.split.empty()) {
      // A hpatches-benchmark split: its test sequences, every one in the tree.
      named = named_split();
      std::map<std::string, int> at;
      for (size_t q = 0; q < names.size(); ++q) at[names[q]] = static_cast<int>(q);
      SplitCase c{opt.split, {}};
      for (const std::string& n : named.test) {
        const auto it = at.find(n);
        if (it == at.end())
          throw InputError(named.source, "split \"" + opt.split + "\" names sequence " + n + ", which is not in " +
                                             (synthetic ? std::string("the synthetic sequences") : opt.root));
        if (std::find(c.seqs.begin(), c.seqs.end(), it->second) == c.seqs.end()) c.seqs.push_back(it->second);
      }
      splits.push_back(std::move(c));
    } else {
      if (opt.splits == Splits::ByType || opt.splits == Splits::I) add_split("i", 'i');
      if (opt.splits == Splits::ByType || opt.splits == Splits::V) add_split("v", 'v');
      if (opt.splits == Splits::Full) add_split("full", 0);
    }
    // by-type: a type the tree does not hold has no case (a tree of v_ sequences only).
    if (opt.splits == Splits::ByType && opt.split.empty()) {
      splits.erase(std::remove_if(splits.begin(), splits.end(), [](const SplitCase& c) { return c.seqs.empty(); }),
                   splits.end());
      if (splits.empty()) throw InputError("no i_ or v_ sequence");
    }
    std::vector<char> wanted(names.size(), 0);
    for (const SplitCase& c : splits)
      for (int q : c.seqs) wanted[q] = 1;
    // hpatches-benchmark's task files: read before any patch (a malformed
    // line fails fast); the sequences they name are described too.
    std::vector<std::vector<HPatchesPairRef>> verif_files;
    std::vector<std::vector<HPatchesPatchRef>> retr_files;
    if (!opt.tasks_dir.empty()) {
      for (int k = 0; k < 3; ++k)
        verif_files.push_back(
            read_hpatches_verification_csv(hpatches_task_file(opt.tasks_dir, kTaskFiles[k], opt.split), names));
      for (int k = 3; k < 5; ++k)
        retr_files.push_back(
            read_hpatches_retrieval_csv(hpatches_task_file(opt.tasks_dir, kTaskFiles[k], opt.split), names));
      for (const auto& f : verif_files)
        for (const HPatchesPairRef& p : f) wanted[p.a.seq] = wanted[p.b.seq] = 1;
      for (const auto& f : retr_files)
        for (const HPatchesPatchRef& r : f) wanted[r.seq] = 1;
    }

    const size_t n_j = kPatchJitters.size();
    const std::string item = synthetic ? src.dataset_ref.name : "hpatches-release";
    auto skeleton = [&](size_t k) {
      const size_t c = k / (splits.size() * n_j), sp = (k / n_j) % splits.size();
      json rec = new_record("patches2d", CaseId{label, component_label(descriptors[c]), item,
                                                splits[sp].name + "@" + jitter_name(kPatchJitters[k % n_j])});
      rec["components"] = {{"descriptor", descriptors[c].to_json()}};
      if (synthetic) rec["components"]["detector"] = detector.to_json();
      return rec;
    };
    // A selection (run --filter / --shard / --resume): only the descriptors
    // of selected cases describe (the sequences are still read and checked:
    // bad input fails every shard alike).
    std::vector<char> selected(descriptors.size() * splits.size() * n_j, 1), desc_needed(descriptors.size(), 1);
    if (s.select) {
      std::fill(desc_needed.begin(), desc_needed.end(), 0);
      for (size_t k = 0; k < selected.size(); ++k)
        if ((selected[k] = s.runs(k, skeleton(k)))) desc_needed[k / (splits.size() * n_j)] = 1;
    }

    // Descriptions: (descriptor, sequence, stack).
    std::vector<std::unique_ptr<Descriptor2D>> descs(descriptors.size());
    std::vector<std::string> desc_error(descriptors.size());
    for (size_t c = 0; c < descriptors.size(); ++c) try {
        descs[c] = reg->create<Descriptor2D>(descriptors[c]);
      } catch (const std::exception& e) {
        desc_error[c] = std::string("cannot create descriptor: ") + e.what();
      }
    const size_t per_desc = names.size() * kStacks;
    std::vector<StackDescription> described(descriptors.size() * per_desc);
    std::vector<std::string> read_error(names.size());
    progress.add_total(static_cast<long>(names.size()));
    fb::parallel_for(size_t(0), names.size(), [&](size_t q) {
      if (!wanted[q]) return progress.tick();
      PatchSequence loaded;
      try {
        loaded = synthetic ? cut[q] : read_hpatches_sequence(opt.root, names[q]);
      } catch (const std::exception& e) {
        read_error[q] = e.what();
        return progress.tick();
      }
      SeqMeta& m = seqs[q];
      m.name = names[q];
      m.count = loaded.count();
      for (int i = 0; i < m.count; ++i) m.ref_std.push_back(patch_std(loaded.ref, i));
      for (size_t c = 0; c < descriptors.size(); ++c)
        for (int st = 0; st < kStacks; ++st) {
          StackDescription& out = described[c * per_desc + q * kStacks + st];
          if (!desc_needed[c]) {
            out.error = "not run: no selected case uses this descriptor";
            continue;
          }
          if (!descs[c]) {
            out.error = desc_error[c];
            continue;
          }
          const PatchJitter j = st == 0 ? PatchJitter::Easy : kPatchJitters[(st - 1) / kPatchTargets];
          const int image = st == 0 ? 0 : (st - 1) % kPatchTargets + 1;
          try {
            // The reference stacks are timed over the repetitions; the targets run once.
            out = describe_stack(*descs[c], loaded.stack(j, image), opt.pad, st == 0 ? s.repetitions : 1);
          } catch (const std::exception& e) {
            out.error = std::string("descriptor: ") + e.what();
          }
        }
      progress.tick();
    });
    // A file that cannot be read is bad input: one line naming it.
    for (const std::string& e : read_error)
      if (!e.empty()) throw InputError(e);

    std::vector<VerifSet> verif;
    std::vector<RetrievalSet> retr;
    if (!opt.tasks_dir.empty()) {
      // Exactly the listed pairs and queries, once every index is known to be in its sequence.
      std::vector<int> counts(seqs.size());
      for (size_t q = 0; q < seqs.size(); ++q) counts[q] = seqs[q].count;
      VerifSet v;
      std::vector<VerifPair>* sets[3] = {&v.pos, &v.intra, &v.inter};
      for (int k = 0; k < 3; ++k) {
        std::vector<HPatchesPatchRef> flat;
        for (const HPatchesPairRef& p : verif_files[k]) {
          flat.push_back(p.a);
          flat.push_back(p.b);
          sets[k]->push_back({p.a.seq, p.a.image, p.a.index, p.b.seq, p.b.image, p.b.index});
        }
        check_hpatches_refs(hpatches_task_file(opt.tasks_dir, kTaskFiles[k], opt.split), flat, counts, names);
      }
      RetrievalSet r;
      std::vector<std::pair<int, int>>* lists[2] = {&r.queries, &r.distractors};
      for (int k = 0; k < 2; ++k) {
        check_hpatches_refs(hpatches_task_file(opt.tasks_dir, kTaskFiles[3 + k], opt.split), retr_files[k], counts,
                            names);
        for (const HPatchesPatchRef& e : retr_files[k]) lists[k]->push_back({e.seq, e.index});
      }
      verif.push_back(std::move(v));
      retr.push_back(std::move(r));
    }
    for (size_t k = 0; k < splits.size() && opt.tasks_dir.empty(); ++k) {
      const std::uint64_t h = name_hash(splits[k].name);
      verif.push_back(draw_verification(seqs, splits[k].seqs, opt.verification_pairs, s.seed * 7919u + h));
      retr.push_back(
          draw_retrieval(seqs, splits[k].seqs, opt.retrieval_queries, opt.retrieval_distractors, s.seed * 104729u + h));
    }

    std::vector<json> records(descriptors.size() * splits.size() * n_j);
    progress.add_total(static_cast<long>(records.size()));
    fb::parallel_for(size_t(0), records.size(), [&](size_t k) {
      if (!selected[k]) return progress.tick();
      const size_t c = k / (splits.size() * n_j), sp = (k / n_j) % splits.size();
      const PatchJitter j = kPatchJitters[k % n_j];
      const std::string cl = component_label(descriptors[c]);
      json rec = skeleton(k);
      // The case is over a split's sequences: its item is the source (as in the case id).
      rec["dataset"] =
          synthetic ? json{{"name", src.dataset_ref.name}, {"params", src.dataset_ref.params.values()}, {"item", item}}
                    : json{{"name", "hpatches-release"}, {"params", {{"root", opt.root}}}, {"item", item}};
      // What defines the case beside its components and source: the split and
      // the jitter (the gate pairs cases by these fields, not by the display id).
      rec["transform"] = {{"name", "hpatches-jitter"},
                          {"params", {{"split", splits[sp].name}, {"jitter", jitter_name(j)}}},
                          {"level", nullptr}};
      // Pairs from the benchmark's files are another case than drawn ones.
      if (!opt.tasks_dir.empty()) rec["transform"]["params"]["pairs"] = "hpatches-benchmark task files";
      json info = {{"source", synthetic ? "synthetic" : "hpatches-release"},
                   {"split", splits[sp].name},
                   {"jitter", jitter_name(j)},
                   {"keypoint_size", kPatchSide / 5.303},
                   {"pad", opt.pad}};
      if (!synthetic) info["root"] = opt.root;
      if (!opt.split.empty()) info["split_source"] = named.source;
      info["pairs"] = opt.tasks_dir.empty() ? "drawn" : "hpatches-benchmark task files";
      if (!opt.tasks_dir.empty()) info["tasks_dir"] = opt.tasks_dir;
      if (synthetic) {
        info["jitter_target_overlap"] = jitter_target_overlap(j);
        info["jitter_magnitude"] = jitter_magnitude_for_overlap(jitter_target_overlap(j));
        info["magnification"] = opt.magnification;
      }
      json seq_names = json::array();
      for (int q : splits[sp].seqs) seq_names.push_back(seqs[q].name);
      info["sequences"] = seq_names;
      rec["patches"] = info;
      std::string err;
      for (int q : splits[sp].seqs)
        for (int st = 0; st < kStacks && err.empty(); ++st)
          if (!described[c * per_desc + q * kStacks + st].error.empty())
            err = seqs[q].name + ": " + described[c * per_desc + q * kStacks + st].error;
      if (splits[sp].seqs.empty()) err = "no sequence of split " + splits[sp].name;
      if (!err.empty()) {
        fail_record(rec, cl + " on " + err);
      } else {
        try {
          evaluate(rec, *descs[c], c, per_desc, described, seqs, splits[sp], verif[sp], retr[sp], j);
        } catch (const std::exception& e) {
          fail_record(rec, std::string("evaluation failed: ") + e.what());
        }
      }
      records[k] = std::move(rec);
      progress.tick();
    });
    keep_selected(s, records, progress);  // run --filter / --shard: the selected cases only
    return records;
  }

  void evaluate(json& rec, const Descriptor2D& desc, size_t c, size_t per_desc,
                const std::vector<StackDescription>& described, const std::vector<SeqMeta>& seqs,
                const SplitCase& split, const VerifSet& verif, const RetrievalSet& retr, PatchJitter j) const {
    const DistanceType dt = desc.distance();
    auto stack = [&](int q, int image) -> const StackDescription& {
      return described[c * per_desc + q * kStacks + stack_index(j, image)];
    };
    long patches = 0, ok = 0, total = 0;
    for (int q : split.seqs) {
      patches += seqs[q].count;
      for (int image = 0; image <= kPatchTargets; ++image)
        for (char o : stack(q, image).ok) {
          ok += o ? 1 : 0;
          ++total;
        }
    }
    set_metric(rec, "sequences", static_cast<double>(split.seqs.size()), "");
    set_metric(rec, "patches", static_cast<double>(patches), "");
    set_metric(rec, "described_share", total > 0 ? static_cast<double>(ok) / total : kNaN, "no patch");

    // Verification.
    auto dists = [&](const std::vector<VerifPair>& v) {
      std::vector<double> d;
      d.reserve(v.size());
      for (const VerifPair& p : v) d.push_back(pair_distance(stack(p.s1, p.t1), p.i1, stack(p.s2, p.t2), p.i2, dt));
      return d;
    };
    const std::vector<double> dp = dists(verif.pos), di = dists(verif.intra), de = dists(verif.inter);
    set_metric(rec, "verification_pairs", static_cast<double>(dp.size()), "");
    const char* no_pairs = "no sequence with two patches";
    const char* no_inter = "inter-sequence negatives need two sequences";
    set_metric(rec, "verification_auc_intra", dp.empty() ? kNaN : verification_balanced_auc(dp, di), no_pairs);
    set_metric(rec, "verification_ap_intra", dp.empty() ? kNaN : verification_imbalanced_ap(dp, di), no_pairs);
    set_metric(rec, "verification_auc_inter", de.empty() ? kNaN : verification_balanced_auc(dp, de), no_inter);
    set_metric(rec, "verification_ap_inter", de.empty() ? kNaN : verification_imbalanced_ap(dp, de), no_inter);

    // Matching: per sequence and target image.
    std::vector<double> aps, srs;
    json per_seq = json::object();
    for (int q : split.seqs) {
      json row = json::array();
      for (int image = 1; image <= kPatchTargets; ++image) {
        const cv::Mat D = distances(stack(q, 0), stack(q, image), dt);
        std::vector<double> nn(D.rows);
        std::vector<char> correct(D.rows);
        for (int i = 0; i < D.rows; ++i) {
          const double* r = D.ptr<double>(i);
          const int best = static_cast<int>(std::min_element(r, r + D.cols) - r);  // first minimum, as np.argmin
          nn[i] = r[best];
          correct[i] = best == i && std::isfinite(r[best]);
        }
        const double ap = patch_matching_ap(nn, correct);
        aps.push_back(ap);
        srs.push_back(static_cast<double>(std::count(correct.begin(), correct.end(), 1)) / D.rows);
        row.push_back(ap);
      }
      per_seq[seqs[q].name] = row;
    }
    set_metric(rec, "matching_map", mean_of_defined(aps), "no patch");
    set_metric(rec, "matching_success", mean_of_defined(srs), "no patch");
    rec["matching_ap_per_sequence"] = per_seq;

    // Retrieval: the query against its 5 targets and the distractors of other sequences.
    set_metric(rec, "retrieval_queries", static_cast<double>(retr.queries.size()), "");
    set_metric(rec, "retrieval_distractors", static_cast<double>(retr.distractors.size()), "");
    const std::vector<int>& pools = retrieval_pool_sizes();
    std::vector<std::vector<double>> ap_at(pools.size());
    for (const auto& [q, i] : retr.queries) {
      const StackDescription& ref = stack(q, 0);
      std::vector<double> pos, dis;
      for (int image = 1; image <= kPatchTargets; ++image) pos.push_back(pair_distance(ref, i, stack(q, image), i, dt));
      for (const auto& [q2, i2] : retr.distractors)
        if (q2 != q) dis.push_back(pair_distance(ref, i, stack(q2, 0), i2, dt));
      // As tasks.py: the first k of [5 positives; the pool without the
      // query's own sequence], however many of those are left.
      for (size_t p = 0; p < pools.size(); ++p)
        if (static_cast<size_t>(pools[p]) <= kPatchTargets + retr.distractors.size())
          ap_at[p].push_back(retrieval_ap(pos, dis, pools[p]));
    }
    // A pool size is scored when the distractor pool holds that many - 5.
    for (size_t p = 0; p < pools.size(); ++p)
      set_metric(rec, "retrieval_map_" + std::to_string(pools[p]),
                 !retr.queries.empty() && ap_at[p].size() == retr.queries.size() ? mean_of_defined(ap_at[p]) : kNaN,
                 retr.queries.empty() ? "no retrieval query (no reference patch with std > 10)"
                                      : "the distractor pool is smaller than this pool size - 5");

    // Timing: the reference stacks' descriptions, summed per repetition over
    // the repetitions every stack has (the series policy may stop one early).
    size_t n_reps = split.seqs.empty() ? 0 : std::numeric_limits<size_t>::max();
    for (int q : split.seqs) n_reps = std::min(n_reps, stack(q, 0).wall.size());
    Samples reference_calls;
    for (size_t t = 0; t < n_reps; ++t) {
      Meter::Reading sum;
      for (int q : split.seqs) {
        const StackDescription& r = stack(q, 0);
        sum += {r.wall[t], r.cpu[t], r.res.minor_faults[t], r.res.rss_growth_kb[t]};
      }
      reference_calls.add(sum);
    }
    json timing = json::object();
    timing["describe"] = timing_json(reference_calls);
    timing["describe"]["input_size"] = patches;
    timing["describe"]["input_unit"] = "patches";
    if (patches > 0 && !reference_calls.wall.empty())
      timing["describe"]["us_per_keypoint"] = 1e3 * median(reference_calls.wall) / patches;
    rec["timing"] = timing;
  }
};

class Patches2D final : public Task {
 public:
  std::unique_ptr<TaskPlan> plan(const json& spec, const std::string& path, const ParamSet& o,
                                 const Registry& reg) const override {
    check_task_keys(spec, path, "patches2d",
                    {"task", "label", "descriptors", "detectors", "dataset", "transforms", "options"});
    auto plan = std::make_unique<Plan>();
    plan->reg = &reg;
    plan->label = spec.value("label", std::string("patches2d"));
    plan->opt = patches2d_params().decode(o);
    plan->descriptors = parse_component_list(spec, "descriptors", Kind<Descriptor2D>::name, path, reg, true);
    plan->synthetic = plan->opt.root.empty();
    if (!plan->opt.tasks_dir.empty() && plan->opt.split.empty())
      throw InputError(path + ".options.tasks_dir", "the task files are per split: give \"split\" (a, b, c, illum, "
                                                    "view, full) with \"tasks_dir\"");
    if (!plan->opt.splits_file.empty() && plan->opt.split.empty())
      throw InputError(path + ".options.splits_file", "give \"split\": the name of one split of the file");
    if (!plan->opt.split.empty() && plan->opt.splits_file.empty() && plan->opt.tasks_dir.empty()) try {
        builtin_hpatches_split(plan->opt.split);
      } catch (const InputError& e) {
        throw InputError(path + ".options.split", e.what());
      }
    if (plan->synthetic) {
      if (!spec.contains("dataset"))
        throw InputError(path, "patches2d needs \"options\": {\"root\": <hpatches-release folder>} or a \"dataset\" "
                               "with \"transforms\" and one of \"detectors\" to cut synthetic patches");
      const auto dets = parse_component_list(spec, "detectors", Kind<Detector2D>::name, path, reg, true);
      if (dets.size() != 1)
        throw InputError(path + ".detectors", "patches2d cuts its patches around one detector's keypoints: give one");
      plan->detector = dets[0];
      plan->src = parse_pair_source(spec, path, reg);
      if (plan->src.transforms.empty()) throw InputError(path + ".transforms", "synthetic patches need transforms");
      for (size_t t = 0; t < plan->src.transforms.size(); ++t)
        if (plan->src.transforms[t].levels.size() != static_cast<size_t>(kPatchTargets))
          throw InputError(path + ".transforms[" + std::to_string(t) + "]",
                           "a patch sequence has 5 target images: give exactly 5 levels, got " +
                               std::to_string(plan->src.transforms[t].levels.size()));
    } else {
      for (const char* k : {"dataset", "transforms", "detectors"})
        if (spec.contains(k))
          throw InputError(path + "." + k,
                           std::string("\"") + k + "\" only applies to synthetic patches (no \"root\")");
    }
    return plan;
  }
};

}  // namespace

void register_patches2d(Registry& r) {
  static const metrics::TaskMetrics decls({&metrics::patches2d_metrics()});
  ComponentInfo i;
  i.name = "patches2d";
  i.doc = "HPatches patch benchmark: verification (ROC AUC, AP), matching (AP) and retrieval (mAP) by split and jitter";
  i.origin = "native";
  i.params = patches2d_params().schema();
  i.extra["metrics"] = decls.directions();
  i.extra["paths_relative_to_suite"] = {"root", "splits_file", "tasks_dir"};
  i.extra["summary"] = {{"metrics", json::array({json::array({"verification_auc_inter", "verif.AUC"}),
                                                 json::array({"verification_ap_inter", "verif.AP"}),
                                                 json::array({"matching_map", "match.mAP"}),
                                                 json::array({"retrieval_map_100", "retr.mAP@100"})})},
                        {"timing", "describe"}};
  i.extra["headline_metrics"] = {"matching_map", "verification_ap_inter"};
  r.add<Task>(i, [](const ParamSet&) { return std::make_unique<Patches2D>(); });
}

}  // namespace fb
