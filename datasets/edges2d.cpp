#include "datasets/edges2d.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "harness/core/errors.hpp"
#include "harness/core/options.hpp"
#include "harness/core/util.hpp"
#include "harness/core/registry.hpp"

namespace fb {

int gray_of(const cv::Vec3b& bgr) {
  cv::Mat m(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), g;
  cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  return g.at<uchar>(0, 0);
}

namespace {

// A random colour whose exact gray value is `gray` (and at least `min_dist`
// from `away` in BGR), channels in [lo, hi].
cv::Vec3b color_with_gray(cv::RNG& rng, int gray, const cv::Vec3b& away, double min_dist, int lo, int hi) {
  for (int tries = 0; tries < 20000; ++tries) {
    const int b = rng.uniform(lo, hi + 1), r = rng.uniform(lo, hi + 1);
    const int g0 = static_cast<int>(std::lround((gray - 0.299 * r - 0.114 * b) / 0.587));
    for (int dg : {0, 1, -1, 2, -2}) {
      const int g = g0 + dg;
      if (g < 0 || g > 255) continue;
      const cv::Vec3b c(static_cast<uchar>(b), static_cast<uchar>(g), static_cast<uchar>(r));
      if (gray_of(c) != gray) continue;
      const double d = cv::norm(cv::Vec3d(c[0], c[1], c[2]) - cv::Vec3d(away[0], away[1], away[2]));
      if (d >= min_dist) return c;
      break;
    }
  }
  throw std::runtime_error("no colour of gray value " + std::to_string(gray) + " at BGR distance " +
                           std::to_string(min_dist) + " from the background");
}

struct Sample {
  cv::Point2d p, n;
  int side;
};

}  // namespace

EdgeItem synthetic_edge_image(const EdgeSynthOptions& o, std::uint64_t seed) {
  cv::RNG rng(seed);
  EdgeItem it;
  const int cols = std::max(1, o.size.width / o.cell), rows = std::max(1, o.size.height / o.cell);
  const int ox0 = (o.size.width - cols * o.cell) / 2, oy0 = (o.size.height - rows * o.cell) / 2;
  it.background = color_with_gray(rng, rng.uniform(95, 161), cv::Vec3b(0, 0, 0), 0, 60, 200);
  const int bg_gray = gray_of(it.background);
  const int n = cols * rows;
  // Exact shares: the first round(f n) of a random permutation are isoluminant (ellipses).
  std::vector<int> perm_iso(n), perm_ell(n);
  std::iota(perm_iso.begin(), perm_iso.end(), 0);
  std::iota(perm_ell.begin(), perm_ell.end(), 0);
  for (int i = n - 1; i > 0; --i) std::swap(perm_iso[i], perm_iso[rng.uniform(0, i + 1)]);
  for (int i = n - 1; i > 0; --i) std::swap(perm_ell[i], perm_ell[rng.uniform(0, i + 1)]);
  std::vector<char> iso(n, 0), ell(n, 0);
  for (int i = 0; i < static_cast<int>(std::lround(o.isoluminant_fraction * n)); ++i) iso[perm_iso[i]] = 1;
  for (int i = 0; i < static_cast<int>(std::lround(o.ellipse_fraction * n)); ++i) ell[perm_ell[i]] = 1;

  const int ss = 4;
  cv::Mat img(o.size, CV_8UC3, cv::Scalar(it.background[0], it.background[1], it.background[2]));
  std::vector<Sample> samples;
  for (int k = 0; k < n; ++k) {
    const int ci = k % cols, cj = k / cols;
    const double ox = ox0 + ci * o.cell, oy = oy0 + cj * o.cell, c = o.cell;
    EdgeShape s;
    s.curved = ell[k];
    s.isoluminant = iso[k];
    s.center = {ox + c / 2 - 0.5 + rng.uniform(-0.05, 0.05) * c, oy + c / 2 - 0.5 + rng.uniform(-0.05, 0.05) * c};
    if (s.isoluminant) {
      s.color = color_with_gray(rng, bg_gray, it.background, o.iso_distance, 0, 255);
    } else {
      int sign = rng.uniform(0, 2) ? 1 : -1;
      int target = bg_gray + sign * static_cast<int>(std::lround(o.contrast));
      if (target < 0 || target > 255) target = bg_gray - sign * static_cast<int>(std::lround(o.contrast));
      target = std::max(0, std::min(255, target));
      s.color = color_with_gray(rng, target, it.background, 0, 0, 255);
    }
    std::vector<cv::Point2d> outline;  // boundary polygon used for rendering
    const int side0 = static_cast<int>(it.sides.size());
    if (s.curved) {
      const double a = rng.uniform(0.28, 0.40) * c, b = a * rng.uniform(0.55, 1.0);
      s.semi_axes = {a, b};
      s.angle_deg = rng.uniform(0.0, 180.0);
      const double ph = s.angle_deg * M_PI / 180;
      const cv::Point2d u(std::cos(ph), std::sin(ph)), v(-std::sin(ph), std::cos(ph));
      it.sides.push_back({k, true, s.isoluminant});
      const double dt = 0.02 / a;
      for (double t = 0; t < 2 * M_PI; t += dt) {
        const cv::Point2d p = s.center + a * std::cos(t) * u + b * std::sin(t) * v;
        const cv::Point2d d = -a * std::sin(t) * u + b * std::cos(t) * v;
        const double l = std::hypot(d.x, d.y);
        samples.push_back({p, cv::Point2d(d.y / l, -d.x / l), side0});
      }
      for (int i = 0; i < 720; ++i) {
        const double t = 2 * M_PI * i / 720;
        outline.push_back(s.center + a * std::cos(t) * u + b * std::sin(t) * v);
      }
    } else {
      const int nv = rng.uniform(3, 6);
      const double R = rng.uniform(0.32, 0.40) * c, phase = rng.uniform(0.0, 2 * M_PI);
      for (int i = 0; i < nv; ++i) {
        const double t = phase + 2 * M_PI * (i + rng.uniform(-0.2, 0.2)) / nv;
        const double r = R * rng.uniform(0.8, 1.0);
        s.corners.push_back(s.center + cv::Point2d(r * std::cos(t), r * std::sin(t)));
      }
      outline = s.corners;
      for (int i = 0; i < nv; ++i) {
        const cv::Point2d A = s.corners[i], B = s.corners[(i + 1) % nv], d = B - A;
        const double L = std::hypot(d.x, d.y);
        const int sid = static_cast<int>(it.sides.size());
        it.sides.push_back({k, false, s.isoluminant});
        const int m = static_cast<int>(std::ceil(L / 0.02));
        for (int j = 0; j <= m; ++j) samples.push_back({A + d * (double(j) / m), cv::Point2d(d.y / L, -d.x / L), sid});
      }
    }
    // Render the cell 4x supersampled; pixel centre x of the image is at big
    // coordinate (x - ox + 0.5) ss - 0.5.
    const int cw = std::min(o.cell, o.size.width - static_cast<int>(ox)),
              ch = std::min(o.cell, o.size.height - static_cast<int>(oy));
    cv::Mat big(ch * ss, cw * ss, CV_8UC3, cv::Scalar(it.background[0], it.background[1], it.background[2]));
    std::vector<cv::Point> pts;
    for (const auto& p : outline)
      pts.emplace_back(static_cast<int>(std::lround(((p.x - ox + 0.5) * ss - 0.5) * 8)),
                       static_cast<int>(std::lround(((p.y - oy + 0.5) * ss - 0.5) * 8)));
    cv::fillPoly(big, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(s.color[0], s.color[1], s.color[2]),
                 cv::LINE_8, 3);
    cv::Mat small;
    cv::resize(big, small, cv::Size(cw, ch), 0, 0, cv::INTER_AREA);
    small.copyTo(img(cv::Rect(static_cast<int>(ox), static_cast<int>(oy), cw, ch)));
    it.shapes.push_back(s);
  }
  // Ground truth: nearest boundary sample of every pixel near the boundary.
  cv::Mat best(o.size, CV_64F, cv::Scalar(1e9));
  it.foot = cv::Mat::zeros(o.size, CV_32FC4);
  it.side = cv::Mat(o.size, CV_32S, cv::Scalar(-1));
  cv::Mat sside(o.size, CV_32S, cv::Scalar(-1));
  for (const auto& s : samples) {
    const int x0 = static_cast<int>(std::floor(s.p.x)), y0 = static_cast<int>(std::floor(s.p.y));
    for (int y = y0; y <= y0 + 1; ++y)
      for (int x = x0; x <= x0 + 1; ++x) {
        if (x < 0 || y < 0 || x >= o.size.width || y >= o.size.height) continue;
        const double d2 = (x - s.p.x) * (x - s.p.x) + (y - s.p.y) * (y - s.p.y);
        if (d2 < best.at<double>(y, x)) {
          best.at<double>(y, x) = d2;
          it.foot.at<cv::Vec4f>(y, x) = cv::Vec4f(float(s.p.x), float(s.p.y), float(s.n.x), float(s.n.y));
          sside.at<int>(y, x) = s.side;
        }
      }
  }
  it.truth = cv::Mat::zeros(o.size, CV_8U);
  for (int y = 0; y < o.size.height; ++y)
    for (int x = 0; x < o.size.width; ++x) {
      const int sd = sside.at<int>(y, x);
      if (sd < 0) continue;
      const cv::Vec4f f = it.foot.at<cv::Vec4f>(y, x);
      const double m = 0.5 * std::max(std::fabs(f[2]), std::fabs(f[3]));
      const double signed_d = (x - f[0]) * f[2] + (y - f[1]) * f[3];
      const double d = std::sqrt(best.at<double>(y, x));
      if (d < m - 1e-9 || (std::fabs(d - m) <= 1e-9 && signed_d > 0)) {
        it.truth.at<uchar>(y, x) = it.sides[sd].isoluminant ? 2 : 1;
        it.side.at<int>(y, x) = sd;
      }
    }
  // Blur and noise.
  cv::Mat f;
  img.convertTo(f, CV_32FC3);
  if (o.blur > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), o.blur, o.blur, cv::BORDER_REFLECT_101);
  if (o.noise > 0) {
    cv::Mat nz(f.size(), CV_32FC3);
    cv::RNG nrng(mix_seed(seed, "noise"));
    nrng.fill(nz, cv::RNG::NORMAL, 0.0, o.noise);
    f += nz;
  }
  f.convertTo(it.image, CV_8UC3);
  return it;
}

namespace {

// The dataset's parameters: count, then EdgeSynthOptions' fields (defaults in
// datasets/edges2d.hpp).
struct SyntheticEdgesOptions {
  int count = 2;
  EdgeSynthOptions synth;
};

const ParamBinding<EdgeSynthOptions>& edge_synth_params() {
  using O = EdgeSynthOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("width", &O::size, &cv::Size::width, 32, 8192, "image width (px)")
          .integer("height", &O::size, &cv::Size::height, 32, 8192, "image height (px)")
          .integer("cell", &O::cell, 24, 1024, "grid cell (px): one shape per cell")
          .number("contrast", &O::contrast, 1.0, 120.0, "gray-level difference of ordinary shapes from the background")
          .number("isoluminant_fraction", &O::isoluminant_fraction, 0.0, 1.0,
                  "share of shapes with the background's gray value")
          .number("ellipse_fraction", &O::ellipse_fraction, 0.0, 1.0,
                  "share of ellipses (others: polygons of 3 to 5 corners)")
          .number("iso_distance", &O::iso_distance, 0.0, 200.0,
                  "minimum BGR distance of an isoluminant colour from the background")
          .number("blur", &O::blur, 0.0, 10.0, "Gaussian blur after rendering (sigma, px)")
          .number("noise", &O::noise, 0.0, 100.0, "additive Gaussian noise per channel (sigma, gray levels), seeded");
  return b;
}

const ParamBinding<SyntheticEdgesOptions>& synthetic_edges_params() {
  using O = SyntheticEdgesOptions;
  static const auto b =
      ParamBinding<O>().integer("count", &O::count, 1, 1000, "number of images").nest(&O::synth, edge_synth_params());
  return b;
}

class SyntheticEdges final : public EdgeDataset {
 public:
  SyntheticEdges(int count, EdgeSynthOptions o) : count_(count), o_(o) {}
  size_t count() const override { return static_cast<size_t>(count_); }
  Footprint footprint() const override {
    Footprint f;
    f.image_pixels = static_cast<double>(o_.size.area());
    f.bytes = count_ * f.image_pixels * 5;  // colour image, truth, footprint
    return f;
  }
  std::vector<EdgeItem> load(std::uint64_t seed) const override {
    std::vector<EdgeItem> out;
    for (int i = 0; i < count_; ++i) {
      EdgeItem it = synthetic_edge_image(o_, mix_seed(seed, "edges-" + std::to_string(i)));
      it.id = "edges-" + std::to_string(i);
      out.push_back(std::move(it));
    }
    return out;
  }

 private:
  int count_;
  EdgeSynthOptions o_;
};

}  // namespace

void register_edge_datasets(Registry& r) {
  ComponentInfo i;
  i.name = "synthetic-edges";
  i.doc = "seeded colour polygons and ellipses with exact edges, ordinary and isoluminant (equal BGR2GRAY value)";
  i.origin = "native";
  i.params = synthetic_edges_params().schema();
  i.check = [](const ParamSet& p, const std::string& path) {
    if (p.get_int("cell") > std::min(p.get_int("width"), p.get_int("height")))
      throw InputError(path + ".cell", "cell " + std::to_string(p.get_int("cell")) +
                                           " exceeds the image's shorter side (" +
                                           std::to_string(std::min(p.get_int("width"), p.get_int("height"))) + ")");
  };
  r.add<EdgeDataset>(i, [](const ParamSet& p) {
    const SyntheticEdgesOptions o = synthetic_edges_params().decode(p);
    return std::make_unique<SyntheticEdges>(o.count, o.synth);
  });
}

}  // namespace fb
