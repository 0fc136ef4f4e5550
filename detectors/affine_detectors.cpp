// `harris-affine` and `hessian-affine`: the points of `harris-laplace` /
// `hessian-laplace` (their parameters, same names), each adapted to an affine
// region by the iterative shape adaptation of Mikolajczyk & Schmid 2004
// (detectors/affine_adaptation.hpp). Output: ellipses through
// detect_regions(); a keypoint's size is the diameter of the circle of the
// ellipse's area. Points whose adaptation is rejected are dropped, and of
// adapted regions that coincide (centres within 1 px, shapes within 5 %:
// several starting points converging to one structure) the strongest is kept.
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "detectors/affine_adaptation.hpp"
#include "detectors/detector2d.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

using Measure = AffineAdaptationOptions::Measure;

const ParamBinding<AffineAdaptationOptions>& affine_params() {
  using O = AffineAdaptationOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("max_iterations", &O::max_iterations, 1, 100, "adaptation iterations before a point is rejected")
          .number("convergence", &O::convergence, 1e-4, 0.5,
                  "stop when 1 - lambda_min(mu) / lambda_max(mu) is below it (epsilon_C)")
          .number("max_elongation", &O::max_elongation, 1.0, 100.0, "reject a region whose axis ratio exceeds it")
          .flag("reselect_scales", &O::reselect_scales,
                "re-select the integration and derivative scales in each iteration")
          .flag("relocalise", &O::relocalise, "move the point to the measure's maximum in each iteration");
  return b;
}

class AffineAdapted final : public Detector2D {
 public:
  AffineAdapted(std::unique_ptr<Detector2D> base, double derivative_ratio, AffineAdaptationOptions o)
      : base_(std::move(base)), ratio_(derivative_ratio), o_(o) {}

  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override { return find_regions(gray8, {}).keypoints; }
  Regions2D find_regions(const cv::Mat& gray8, const InputSource& source) const override {
    const std::vector<cv::KeyPoint> start = base_->detect(gray8, source);
    cv::Mat img;
    gray8.convertTo(img, CV_32F, 1.0 / 255.0);
    const AdaptationPyramid pyr(img, o_.max_sigma);
    Regions2D out;
    for (const cv::KeyPoint& k : start) {
      const double si = k.size / (2.0 * o_.region_scale);
      const auto a = adapt_affine(pyr, cv::Point2d(k.pt), si, ratio_ * si, o_);
      if (!a) continue;
      const AffineShape s = a->shape(o_.region_scale);
      if (duplicate(out, a->pt, s)) continue;
      cv::KeyPoint kp = k;
      kp.pt = cv::Point2f(static_cast<float>(a->pt.x), static_cast<float>(a->pt.y));
      kp.size = equal_area_diameter(s);
      out.keypoints.push_back(kp);
      out.shapes.push_back(s);
    }
    return out;
  }
  bool provides_affine() const override { return true; }
  bool provides_scale() const override { return true; }
  bool provides_orientation() const override { return false; }

 private:
  // The keypoints come strongest first (detect()'s canonical order), so an
  // earlier region of the same centre and shape is the stronger one.
  static bool duplicate(const Regions2D& r, cv::Point2d p, const AffineShape& s) {
    for (size_t i = 0; i < r.keypoints.size(); ++i) {
      const AffineShape& t = r.shapes[i];
      const double n = std::sqrt(double(s.a) * s.a + 2.0 * s.b * s.b + double(s.c) * s.c);
      const double d = std::sqrt(double(s.a - t.a) * (s.a - t.a) + 2.0 * (s.b - t.b) * (s.b - t.b) +
                                 double(s.c - t.c) * (s.c - t.c));
      if (std::hypot(r.keypoints[i].pt.x - p.x, r.keypoints[i].pt.y - p.y) < 1.0 && d < 0.05 * n) return true;
    }
    return false;
  }
  std::unique_ptr<Detector2D> base_;
  double ratio_;
  AffineAdaptationOptions o_;
};

// Registers `name`: `base`'s parameters (forwarded to it) and the adaptation's.
void add_affine(Registry& r, const std::string& name, const std::string& base, Measure measure,
                const std::string& doc) {
  const ComponentInfo* b = r.find(base, "detector2d");
  if (!b) throw std::logic_error(name + ": register " + base + " first");
  ComponentInfo info;
  info.name = name;
  info.doc = doc;
  info.origin = "native";
  info.extra["provides_scale"] = true;
  info.extra["provides_orientation"] = false;
  info.extra["provides_affine"] = true;
  info.params = b->params;
  for (const ParamSpec& s : affine_params().schema().specs()) info.params.add(s);
  info.check = b->check;
  const ParamSchema base_schema = b->params;
  r.add<Detector2D>(info, [name, base, measure, base_schema](const ParamSet& p, const Registry& reg) {
    json given = json::object();
    for (const ParamSpec& s : base_schema.specs())
      if (p.given(s.name)) given[s.name] = p.values().at(s.name);
    const ComponentRef ref = reg.resolve(json{{"name", base}, {"params", given}}, "detector2d", name);
    AffineAdaptationOptions o = affine_params().decode(p);
    o.measure = measure;
    o.region_scale = ref.params.get_double("region_scale");
    const double sigma_0 = ref.params.get_double("sigma_0"), step = ref.params.get_double("scale_step");
    o.max_sigma = sigma_0 * std::pow(step, ref.params.get_int("levels") + 1);
    o.min_sigma = sigma_0 / step;
    const double ratio = base_schema.find("derivative_ratio") ? ref.params.get_double("derivative_ratio") : 0.7;
    return std::make_unique<AffineAdapted>(reg.create<Detector2D>(ref), ratio, o);
  });
}

}  // namespace

void register_affine_detectors(Registry& r) {
  add_affine(r, "harris-affine", "harris-laplace", Measure::Harris,
             "harris-laplace points adapted to affine regions by the second-moment matrix (Mikolajczyk & Schmid "
             "2004; native)");
  add_affine(r, "hessian-affine", "hessian-laplace", Measure::Hessian,
             "hessian-laplace points adapted to affine regions by the second-moment matrix (Mikolajczyk & Schmid "
             "2004; native)");
}

}  // namespace fb
