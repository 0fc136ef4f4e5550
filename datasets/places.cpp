// The seeded synthetic place world (dataset-places "synthetic-places").
// Stands in for the exploration video of J. Kosecka et al., "Qualitative
// image based localization in indoor environments", CVPR 2003, as the seed
// (P. Robertson, "Introduction to SLAM, Part II") describes it:
//  - places are distinct textured scenes, each 2x as wide as a frame: crops
//    of opencv-doc natural images (default; place p uses image p mod k, later
//    uses zoomed crops of it, so larger worlds alias), or procedural "shapes"
//    images (sparse: few features per view);
//  - the place graph is a corridor ring 0-1-...-(n-1)-0 with `junctions`
//    extra seeded edges;
//  - a route is a sequence of consecutive views, as from a video: it dwells
//    at each place for `dwell_min`..`dwell_max` frames (6-14), the camera
//    sliding along the scene, then moves to a neighbour on the graph (never
//    straight back when another neighbour exists). The exploration route
//    walks the corridor 0..n-1 with clean views; test and training routes
//    are seeded random walks;
//  - every frame passes through featbench's registered transforms (viewpoint,
//    scale, illumination, noise) at mild random levels; the first and last
//    `boundary_frames` of each visit show the previous / next place over 10 %
//    to `boundary_share` (35 %) of the view;
//  - single-view recognition fails mostly on isolated views inside a place,
//    as in the seed's experiments: each interior frame (not on a boundary,
//    not right after another such frame) is, with probability
//    `occluded_fraction` (0.2), mostly occluded (55 % to `occluder_share` of
//    the view, full height) by a random part of another place's scene: a
//    view dominated by texture that belongs elsewhere (perceptual aliasing),
//    which votes confidently for that place; else with probability
//    `degraded_fraction` (0.3) heavily degraded by one or two of blur σ 3–6,
//    noise σ 20–40, gain 0.15–0.3, a 45–65° tilt (few, noisy votes).
//  The place graph, not any tuning, lets a filter correct those frames: the
//  aliased place is rarely a neighbour, and a degraded view hardly moves the
//  belief. Transitions stay a minority of the single-view errors (the
//  places task reports single_view_boundary_error_share).
// Every random choice is drawn from the seed the harness passes (per route
// and per frame), so the world does not depend on thread count.
#include "datasets/places.hpp"

#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <random>
#include <set>
#include <sstream>
#include <sys/stat.h>

#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "datasets/images2d.hpp"
#include "datasets/transforms2d.hpp"
#include "harness/core/util.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

std::vector<std::string> split_names(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string place_name(int i) { return "p" + std::to_string(i); }

struct WorldOptions {
  enum class Texture { Synthetic, Natural };
  int places = 8;
  int junctions = 2;
  cv::Size frame{320, 240};
  Texture texture = Texture::Natural;
  // Comma-separated (split_names), texture natural only.
  std::string images = "baboon.jpg,fruits.jpg,building.jpg,leuvenA.jpg,home.jpg,aero1.jpg,board.jpg,messi5.jpg,starry_"
                       "night.jpg,graf1.png,"
                       "butterfly.jpg,orange.jpg";
  int exploration_frames = 4;
  int training_routes = 1;
  int test_routes = 2;
  int route_length = 80;
  int dwell_min = 6;
  int dwell_max = 14;
  int boundary_frames = 1;
  double boundary_share = 0.35;
  double degraded_fraction = 0.3;
  double occluded_fraction = 0.2;
  double occluder_share = 0.8;
  double viewpoint = 25.0;
  int outside_places = 0;
};

const ParamBinding<WorldOptions>& world_params() {
  using O = WorldOptions;
  using T = O::Texture;
  static const auto b =
      ParamBinding<O>()
          .integer("places", &O::places, 2, 500, "number of places")
          .integer("junctions", &O::junctions, 0, 1000, "extra seeded edges beyond the corridor ring")
          .integer("width", &O::frame, &cv::Size::width, 64, 4096, "frame width (px); a place's scene is twice as wide")
          .integer("height", &O::frame, &cv::Size::height, 64, 4096, "frame height (px)")
          .choice("texture", &O::texture, EnumTable<T>{{"synthetic", T::Synthetic}, {"natural", T::Natural}},
                  "synthetic: procedural shapes per place; natural: crops of the opencv-doc images in 'images'")
          .text("images", &O::images,
                "texture=natural: comma-separated files under examples/data/ (place p uses image p mod count)")
          .integer("exploration_frames", &O::exploration_frames, 1, 100, "frames per place on the exploration route")
          .integer("training_routes", &O::training_routes, 0, 100, "unlabelled routes for Baum-Welch")
          .integer("test_routes", &O::test_routes, 1, 100, "test routes (one case each)")
          .integer("route_length", &O::route_length, 1, 1000000, "frames per training or test route")
          .integer("dwell_min", &O::dwell_min, 1, 1000, "fewest frames per visit of a place")
          .integer("dwell_max", &O::dwell_max, 1, 1000, "most frames per visit of a place")
          .integer("boundary_frames", &O::boundary_frames, 0, 100,
                   "frames at each end of a visit that show the neighbouring place too")
          .number("boundary_share", &O::boundary_share, 0.1, 0.95,
                  "largest share of a boundary frame showing the neighbour (smallest: 0.1)")
          .number("degraded_fraction", &O::degraded_fraction, 0.0, 1.0,
                  "probability that an interior route frame is heavily degraded (two of: blur, noise, darkness, tilt)")
          .number("occluded_fraction", &O::occluded_fraction, 0.0, 1.0,
                  "probability that an interior route frame is mostly occluded by another place's texture")
          .number("occluder_share", &O::occluder_share, 0.1, 1.0,
                  "largest share of an occluded view covered (smallest: 0.55 or this)")
          .number("viewpoint", &O::viewpoint, 0.0, 70.0, "largest mild tilt of a route frame (degrees)")
          .integer("outside_places", &O::outside_places, 0, 1000,
                   "training places outside the map (FAB-MAP's sampled new-place likelihood: hmm "
                   "new_place_likelihood \"sampled\"): made like the places from their own seed stream, each seen "
                   "by exploration_frames clean views, never on a route");
  return b;
}

// Heavy degradations of a degraded frame (one or two of the four, each at
// a level drawn uniformly in its range).
constexpr double kBlur[2] = {3.0, 6.0};     // Gaussian sigma (px)
constexpr double kNoise[2] = {20.0, 40.0};  // sigma (gray levels)
constexpr double kGain[2] = {0.15, 0.3};
constexpr double kTilt[2] = {45.0, 65.0};  // degrees

// What a frame shows, drawn sequentially; rendered in parallel.
struct FramePlan {
  int place = 0, other = -1;  // other: neighbouring place in view
  bool other_left = false;    // entering (previous place on the left) or leaving
  double share = 0, pos = 0.5;
  bool degraded = false;
  int occluder = -1;  // place whose texture occludes most of the view
  std::uint64_t seed = 0;
};

class SyntheticPlaces final : public PlaceDataset {
 public:
  SyntheticPlaces(WorldOptions o, const Registry& reg) : o_(std::move(o)), reg_(reg) {}

  void check() const override {
    if (o_.texture != WorldOptions::Texture::Natural) return;
    // Structure and size of every texture image (truncated files refused), as the 2D datasets do.
    for (const auto& f : split_names(o_.images)) check_image_file(data_path("data/", f));
  }
  size_t test_routes() const override { return static_cast<size_t>(o_.test_routes); }
  int outside_places() const override { return o_.outside_places; }
  std::vector<std::string> place_names() const override {
    std::vector<std::string> names;
    for (int i = 0; i < o_.places; ++i) names.push_back(place_name(i));
    return names;
  }
  Footprint footprint() const override {
    Footprint f;
    f.frames = static_cast<double>(o_.training_routes + o_.test_routes) * o_.route_length +
               static_cast<double>(o_.places + o_.outside_places) * o_.exploration_frames;
    f.image_pixels = 2.0 * o_.frame.area();  // a place's scene is twice a frame's width
    f.bytes = f.frames * o_.frame.area() * 4 +
              (o_.places + o_.outside_places) * f.image_pixels * 3;  // frames (colour, gray), scenes
    return f;
  }

  PlaceWorld load(std::uint64_t seed) const override {
    PlaceWorld w;
    const int n = o_.places;
    w.graph.neighbours.resize(n);
    for (int i = 0; i < n; ++i) w.graph.names.push_back(place_name(i));
    auto link = [&](int a, int b) {
      if (a == b) return;
      auto& na = w.graph.neighbours[a];
      if (std::find(na.begin(), na.end(), b) != na.end()) return;
      na.push_back(b);
      w.graph.neighbours[b].push_back(a);
    };
    for (int i = 0; i + 1 < n; ++i) link(i, i + 1);
    if (n > 2) link(n - 1, 0);
    std::mt19937_64 g(mix_seed(seed, "graph"));
    for (int k = 0, tries = 0; k < o_.junctions && n > 3 && tries < 100 * (o_.junctions + 1); ++tries) {
      const int a = static_cast<int>(g() % n), b = static_cast<int>(g() % n);
      const auto& na = w.graph.neighbours[a];
      if (a == b || std::find(na.begin(), na.end(), b) != na.end()) continue;
      link(a, b);
      ++k;
    }
    for (auto& nb : w.graph.neighbours) std::sort(nb.begin(), nb.end());

    const std::vector<cv::Mat> scenes = make_scenes(seed, 0, n, "");
    auto transform = [&](const char* name) { return reg_.create<Transform2D>(reg_.resolve(name, "transform2d", "$")); };
    Tools t{transform("viewpoint"), transform("scale"), transform("illumination"), transform("noise"),
            transform("blur")};

    // Exploration: the corridor 0..n-1, clean views spread over each scene.
    { w.exploration = render("exploration", clean_views(n, seed, "exploration/"), scenes, t, false); }
    if (o_.outside_places > 0) {
      // Outside places: scenes n, n+1, ... of the same recipe (natural: the next images of the list, then
      // zoomed crops), from their own seed stream ("outside/..."), so the world's places and routes are the
      // same with and without them.
      const std::vector<cv::Mat> outside = make_scenes(seed, n, o_.outside_places, "outside/");
      w.outside = render("outside", clean_views(o_.outside_places, seed, "outside/view/"), outside, t, false);
      w.outside_places = o_.outside_places;
    }
    for (int r = 0; r < o_.training_routes; ++r)
      w.training.push_back(random_route("train-" + std::to_string(r), w.graph, seed, scenes, t));
    for (int r = 0; r < o_.test_routes; ++r)
      w.test.push_back(random_route("test-" + std::to_string(r), w.graph, seed, scenes, t));
    return w;
  }

 private:
  struct Tools {
    std::unique_ptr<Transform2D> viewpoint, scale, illumination, noise, blur;
  };

  // exploration_frames clean views of each of `count` places, spread over the scene.
  std::vector<FramePlan> clean_views(int count, std::uint64_t seed, const std::string& stream) const {
    std::vector<FramePlan> plan;
    for (int p = 0; p < count; ++p)
      for (int k = 0; k < o_.exploration_frames; ++k) {
        FramePlan f;
        f.place = p;
        f.pos = o_.exploration_frames == 1 ? 0.5 : 0.1 + 0.8 * k / (o_.exploration_frames - 1);
        f.seed = mix_seed(seed, stream + std::to_string(plan.size()));
        plan.push_back(f);
      }
    return plan;
  }

  // Scenes of places first .. first + count - 1 (the world's: first 0; outside places: first n,
  // their random draws prefixed by `stream`).
  std::vector<cv::Mat> make_scenes(std::uint64_t seed, int first, int count, const std::string& stream) const {
    const cv::Size ss(2 * o_.frame.width, o_.frame.height);
    std::vector<cv::Mat> scenes(count);
    if (o_.texture == WorldOptions::Texture::Natural) {
      std::vector<cv::Mat> imgs;
      for (const auto& f : split_names(o_.images)) imgs.push_back(read_image(data_path("data/", f)));
      for (int q = 0; q < count; ++q) {
        // Place p: image p mod k; further uses of an image take other crops.
        const int p = first + q;
        const cv::Mat& img = imgs[p % imgs.size()];
        const int use = p / static_cast<int>(imgs.size());
        const double s = std::max(static_cast<double>(ss.height) / img.rows, static_cast<double>(ss.width) / img.cols);
        cv::Mat big;
        cv::resize(img, big, cv::Size(), s * (1 + 0.35 * use), s * (1 + 0.35 * use), cv::INTER_AREA);
        std::mt19937_64 g(mix_seed(seed, stream + "crop/" + std::to_string(p)));
        const int x0 = big.cols > ss.width ? static_cast<int>(g() % (big.cols - ss.width + 1)) : 0;
        const int y0 = big.rows > ss.height ? static_cast<int>(g() % (big.rows - ss.height + 1)) : 0;
        cv::Mat gray;
        cv::cvtColor(big(cv::Rect(x0, y0, ss.width, ss.height)), gray, cv::COLOR_BGR2GRAY);
        scenes[q] = gray;
      }
    } else {
      fb::parallel_for(0, count, [&](int q) {
        const int p = first + q;
        cv::Mat img = synthetic_image(SyntheticKind::Shapes, ss, mix_seed(seed, stream + "scene/" + std::to_string(p)));
        cv::Mat gray;
        if (img.channels() == 3) cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
        else gray = img;
        scenes[q] = gray;
      });
    }
    return scenes;
  }

  PlaceRoute random_route(const std::string& id, const PlaceGraph& graph, std::uint64_t seed,
                          const std::vector<cv::Mat>& scenes, const Tools& t) const {
    std::mt19937_64 g(mix_seed(seed, "route/" + id));
    auto uni = [&](double a, double b) { return a + (b - a) * static_cast<double>(g() >> 11) * 0x1.0p-53; };
    const int n = graph.size();
    int prev = -1, cur = static_cast<int>(g() % n);
    std::vector<FramePlan> plan;
    while (static_cast<int>(plan.size()) < o_.route_length) {
      const auto& nb = graph.neighbours[cur];
      std::vector<int> options;
      for (int q : nb)
        if (q != prev || nb.size() == 1) options.push_back(q);
      const int next = options.empty() ? cur : options[g() % options.size()];
      const int dwell = o_.dwell_min + static_cast<int>(g() % (o_.dwell_max - o_.dwell_min + 1));
      for (int k = 0; k < dwell && static_cast<int>(plan.size()) < o_.route_length; ++k) {
        FramePlan f;
        f.place = cur;
        f.pos = std::clamp((k + uni(0.2, 0.8)) / dwell, 0.0, 1.0);
        if (k < o_.boundary_frames && prev >= 0) {
          f.other = prev;
          f.other_left = true;
        } else if (k >= dwell - o_.boundary_frames && next != cur) {
          f.other = next;
        }
        f.share = f.other >= 0 ? uni(0.1, std::max(0.1, o_.boundary_share)) : 0;
        // Isolated events inside a visit (never on a boundary frame, never
        // two in a row): a heavily degraded view, or a view mostly occluded
        // by texture that belongs to another place (a poster, a door, a
        // passer-by seen elsewhere: perceptual aliasing).
        const bool free = f.other < 0 && (plan.empty() || !(plan.back().degraded || plan.back().occluder >= 0));
        const double u = uni(0, 1);
        if (free && n > 1 && u < o_.occluded_fraction) {
          f.occluder = static_cast<int>(g() % (n - 1));
          if (f.occluder >= cur) ++f.occluder;
        } else if (free && u < o_.occluded_fraction + o_.degraded_fraction) {
          f.degraded = true;
        }
        f.seed = mix_seed(seed, id + "/" + std::to_string(plan.size()));
        plan.push_back(f);
      }
      prev = cur;
      cur = next;
    }
    return render(id, plan, scenes, t, true);
  }

  PlaceRoute render(const std::string& id, const std::vector<FramePlan>& plan, const std::vector<cv::Mat>& scenes,
                    const Tools& t, bool varied) const {
    PlaceRoute r;
    r.id = id;
    r.frames.resize(plan.size());
    const int W = o_.frame.width;
    fb::parallel_for(size_t(0), plan.size(), [&](size_t k) {
      const FramePlan& f = plan[k];
      const cv::Mat& sc = scenes[f.place];
      const int x0 = static_cast<int>(std::lround(f.pos * (sc.cols - W)));
      cv::Mat view = sc(cv::Rect(x0, 0, W, sc.rows)).clone();
      if (f.other >= 0) {
        // The neighbouring scene's facing end fills `share` of the view.
        const cv::Mat& os = scenes[f.other];
        const int w = std::clamp(static_cast<int>(std::lround(f.share * W)), 1, W - 1);
        if (f.other_left) {
          os(cv::Rect(os.cols - w, 0, w, os.rows)).copyTo(view(cv::Rect(0, 0, w, view.rows)));
        } else {
          os(cv::Rect(0, 0, w, os.rows)).copyTo(view(cv::Rect(W - w, 0, w, view.rows)));
        }
      }
      std::mt19937_64 g(f.seed);
      auto uni = [&](double a, double b) { return a + (b - a) * static_cast<double>(g() >> 11) * 0x1.0p-53; };
      auto sub = [&](std::uint64_t i) { return mix_seed(f.seed, std::to_string(i)); };
      if (f.occluder >= 0) {
        // A near object covers 55 % to occluder_share of the view (full
        // height, at a random offset), showing a random part of another
        // place's scene.
        const cv::Mat& os = scenes[f.occluder];
        const double lo = std::min(0.55, o_.occluder_share);
        const int w = std::clamp(static_cast<int>(std::lround(uni(lo, o_.occluder_share) * W)), 1, W);
        const int at = static_cast<int>(std::lround(uni(0, 1) * (W - w)));
        const int from = static_cast<int>(std::lround(uni(0, 1) * (os.cols - w)));
        os(cv::Rect(from, 0, w, os.rows)).copyTo(view(cv::Rect(at, 0, w, view.rows)));
      }
      if (varied) {
        view = t.viewpoint->apply(view, uni(-o_.viewpoint, o_.viewpoint), sub(1)).image;
        view = t.scale->apply(view, uni(0.85, 1.2), sub(2)).image;
        view = t.illumination->apply(view, uni(0.75, 1.25), sub(3)).image;
        view = t.noise->apply(view, 3, sub(4)).image;
      }
      if (f.degraded) {
        // One or two heavy degradations (motion blur, sensor noise in the
        // dark, under-exposure, a sharp turn of the camera).
        const int a = static_cast<int>(g() % 4);
        const int b = uni(0, 1) < 0.5 ? (a + 1 + static_cast<int>(g() % 3)) % 4 : a;
        for (int d : std::set<int>{a, b}) {
          if (d == 0) view = t.blur->apply(view, uni(kBlur[0], kBlur[1]), sub(5)).image;
          if (d == 1) view = t.noise->apply(view, uni(kNoise[0], kNoise[1]), sub(6)).image;
          if (d == 2) view = t.illumination->apply(view, uni(kGain[0], kGain[1]), sub(7)).image;
          if (d == 3) {
            // Sequenced draws (operand order is unspecified in C++): sign, then size, as GCC did.
            const double sign = uni(0, 1) < 0.5 ? -1 : 1;
            const double tilt = uni(kTilt[0], kTilt[1]);
            view = t.viewpoint->apply(view, sign * tilt, sub(8)).image;
          }
        }
      }
      PlaceFrame& out = r.frames[k];
      out.gray = view;
      out.place = f.place;
      out.boundary = f.other >= 0;
      out.degraded = f.degraded;
      out.occluded = f.occluder >= 0;
    });
    return r;
  }

  WorldOptions o_;
  const Registry& reg_;  // the registry this dataset was built from (its transforms)
};

}  // namespace

void register_place_datasets(Registry& r) {
  ComponentInfo i;
  i.name = "synthetic-places";
  i.doc = "seeded world of textured places on a corridor ring with junctions: exploration, training and test routes";
  i.origin = "native";
  i.params = world_params().schema();
  i.check = [](const ParamSet& p, const std::string& path) {
    if (p.get_int("dwell_min") > p.get_int("dwell_max"))
      throw InputError(path + ".dwell_min", "dwell_min " + std::to_string(p.get_int("dwell_min")) +
                                                " exceeds dwell_max " + std::to_string(p.get_int("dwell_max")));
    if (p.get_string("texture") == "natural" && split_names(p.get_string("images")).empty())
      throw InputError(path + ".images", "no image named");
    if (p.given("images") && p.get_string("texture") != "natural")
      throw InputError(path + ".images", "'images' only applies with texture \"natural\"");
  };
  r.add<PlaceDataset>(i, [](const ParamSet& p, const Registry& reg) {
    return std::make_unique<SyntheticPlaces>(world_params().decode(p), reg);
  });
}

}  // namespace fb
