// `mser.opencv`: maximally stable extremal regions (J. Matas et al., "Robust
// wide baseline stereo from maximally stable extremal regions", BMVC 2002),
// OpenCV's cv::MSER (bright and dark regions of a gray image), each region
// fitted by the ellipse of its pixels' first and second moments, as VGG's
// mser binary of the Mikolajczyk et al. 2005 comparison represents them: with
// mean m and covariance C of the region's pixel coordinates, the ellipse
// (x - m)^T (4 C)^-1 (x - m) <= 1 (a uniform ellipse of semi-axes a, b has
// C = diag(a^2, b^2) / 4, so it is the region's own extent). Keypoint
// response = the region's area in pixels (MSER has no strength; larger
// regions first), size = the diameter of the circle of the ellipse's area.
#include <opencv2/features2d.hpp>

#include <cmath>

#include "detectors/affine_adaptation.hpp"
#include "detectors/detector2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct MserOptions {
  int delta = 5;
  int min_area = 60;
  int max_area = 14400;
  double max_variation = 0.25;
  double min_diversity = 0.2;
};

const ParamBinding<MserOptions>& mser_params() {
  using O = MserOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("delta", &O::delta, 1, 100, "intensity step over which stability is measured")
          .integer("min_area", &O::min_area, 1, 10000000, "smallest region (px)")
          .integer("max_area", &O::max_area, 1, 100000000, "largest region (px)")
          .number("max_variation", &O::max_variation, 0.0, 10.0, "largest relative area change over delta (stability)")
          .number("min_diversity", &O::min_diversity, 0.0, 1.0,
                  "prune a region whose parent is less than this much larger");
  return b;
}

class Mser final : public Detector2D {
 public:
  explicit Mser(MserOptions o) : o_(o) {}
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override { return find_regions(gray8, {}).keypoints; }
  Regions2D find_regions(const cv::Mat& gray8, const InputSource&) const override {
    cv::Ptr<cv::MSER> m = cv::MSER::create(o_.delta, o_.min_area, o_.max_area, o_.max_variation, o_.min_diversity);
    std::vector<std::vector<cv::Point>> regions;
    std::vector<cv::Rect> boxes;
    m->detectRegions(gray8, regions, boxes);
    Regions2D out;
    for (const auto& pts : regions) {
      if (pts.size() < 3) continue;
      double sx = 0, sy = 0;
      for (const cv::Point& p : pts) {
        sx += p.x;
        sy += p.y;
      }
      const double n = static_cast<double>(pts.size()), mx = sx / n, my = sy / n;
      double cxx = 0, cxy = 0, cyy = 0;
      for (const cv::Point& p : pts) {
        cxx += (p.x - mx) * (p.x - mx);
        cxy += (p.x - mx) * (p.y - my);
        cyy += (p.y - my) * (p.y - my);
      }
      // + 1/12: each pixel is a unit square, not a point (keeps one-pixel-wide regions non-degenerate).
      cxx = 4 * (cxx / n + 1.0 / 12);
      cxy = 4 * (cxy / n);
      cyy = 4 * (cyy / n + 1.0 / 12);
      const double det = cxx * cyy - cxy * cxy;
      if (!(det > 0)) continue;
      const AffineShape s{static_cast<float>(cyy / det), static_cast<float>(-cxy / det), static_cast<float>(cxx / det)};
      if (!(s.a > 0 && s.c > 0 && double(s.a) * s.c - double(s.b) * s.b > 0)) continue;  // float rounding
      out.keypoints.emplace_back(cv::Point2f(static_cast<float>(mx), static_cast<float>(my)), equal_area_diameter(s),
                                 -1.f, static_cast<float>(n));
      out.shapes.push_back(s);
    }
    return out;
  }
  bool provides_affine() const override { return true; }
  bool provides_scale() const override { return true; }
  bool provides_orientation() const override { return false; }

 private:
  MserOptions o_;
};

}  // namespace

void register_mser_opencv(Registry& r) {
  ComponentInfo info;
  info.name = "mser.opencv";
  info.doc = "maximally stable extremal regions (cv::MSER), fitted by the ellipse of their second moments";
  info.origin = "opencv";
  info.extra["provides_scale"] = true;
  info.extra["provides_orientation"] = false;
  info.extra["provides_affine"] = true;
  info.params = mser_params().schema();
  info.check = [](const ParamSet& p, const std::string& path) {
    if (p.get_int("min_area") >= p.get_int("max_area"))
      throw InputError(path + ".min_area", "min_area must be below max_area");
  };
  r.add<Detector2D>(info, [](const ParamSet& p) { return std::make_unique<Mser>(mser_params().decode(p)); });
}

}  // namespace fb
