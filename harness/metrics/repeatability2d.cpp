#include "harness/metrics/repeatability2d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include "harness/geometry/geometry2d.hpp"

namespace fb {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool bbox_inside(const Ellipse& e, cv::Size s) {
  const cv::Vec2d h = ellipse_half_extent(e);
  return e.c.x - h[0] > 0 && e.c.x + h[0] < s.width && e.c.y - h[1] > 0 && e.c.y + h[1] < s.height;
}

// Uniform grid over points for radius queries (the spatial index that keeps
// the candidate search near-linear instead of nA x nB).
class Grid {
 public:
  Grid(const std::vector<cv::Point2d>& pts, double cell) : pts_(pts), cell_(cell) {
    if (pts.empty()) return;
    double x0 = pts[0].x, y0 = pts[0].y, x1 = x0, y1 = y0;
    for (const auto& p : pts) {
      x0 = std::min(x0, p.x);
      y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x);
      y1 = std::max(y1, p.y);
    }
    ox_ = x0;
    oy_ = y0;
    nx_ = static_cast<int>((x1 - x0) / cell_) + 1;
    ny_ = static_cast<int>((y1 - y0) / cell_) + 1;
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    std::vector<int> cell_of(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      cell_of[i] = index(pts[i]);
      ++start_[cell_of[i] + 1];
    }
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    items_.resize(pts.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < pts.size(); ++i) items_[fill[cell_of[i]]++] = static_cast<int>(i);
    sorted_.reserve(pts.size());
    for (int j : items_) sorted_.push_back(pts[j]);
  }
  // Calls f(k) for every point with |p - q| < r, k its position in the
  // grid's cell order (item(k) its index; increasing within a cell), so that
  // data kept in that order (point(k)) is read sequentially, cell by cell.
  template <class F>
  void query_sorted(cv::Point2d q, double r, F f) const {
    if (pts_.empty()) return;
    const int cx0 = std::max(0, static_cast<int>(std::floor((q.x - r - ox_) / cell_)));
    const int cy0 = std::max(0, static_cast<int>(std::floor((q.y - r - oy_) / cell_)));
    const int cx1 = std::min(nx_ - 1, static_cast<int>(std::floor((q.x + r - ox_) / cell_)));
    const int cy1 = std::min(ny_ - 1, static_cast<int>(std::floor((q.y + r - oy_) / cell_)));
    const double r2 = r * r;
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) {
        const int c = cy * nx_ + cx;
        for (int k = start_[c]; k < start_[c + 1]; ++k) {
          const cv::Point2d d = sorted_[k] - q;
          if (d.dot(d) < r2) f(k);
        }
      }
  }
  // Calls f(j) for every point j with |p_j - q| < r, in increasing j within a cell.
  template <class F>
  void query(cv::Point2d q, double r, F f) const {
    query_sorted(q, r, [&](int k) { f(items_[k]); });
  }
  int item(int k) const { return items_[k]; }
  const cv::Point2d& point(int k) const { return sorted_[k]; }
  const std::vector<int>& items() const { return items_; }

 private:
  int index(cv::Point2d p) const {
    const int cx = std::min(nx_ - 1, static_cast<int>((p.x - ox_) / cell_));
    const int cy = std::min(ny_ - 1, static_cast<int>((p.y - oy_) / cell_));
    return cy * nx_ + cx;
  }
  const std::vector<cv::Point2d>& pts_;
  double cell_, ox_ = 0, oy_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_, items_;
  std::vector<cv::Point2d> sorted_;  // the points in cell order
};

struct Pair {
  double err;
  int i, j;
  bool operator<(const Pair& o) const { return std::tie(err, i, j) < std::tie(o.err, o.i, o.j); }
};

// Greedy one-to-one assignment by increasing error (ties by index: deterministic).
std::vector<Pair> greedy_one_to_one(std::vector<Pair> pairs, size_t na, size_t nb) {
  std::sort(pairs.begin(), pairs.end());
  std::vector<char> used_a(na, 0), used_b(nb, 0);
  std::vector<Pair> out;
  for (const auto& p : pairs) {
    if (used_a[p.i] || used_b[p.j]) continue;
    used_a[p.i] = used_b[p.j] = 1;
    out.push_back(p);
  }
  return out;
}

// Keypoint k's region: its affine shape when the detector gave one, else its circle.
Ellipse region_of(const std::vector<cv::KeyPoint>& kps, const std::vector<AffineShape>& shapes, size_t k,
                  double magnification) {
  if (shapes.empty()) return keypoint_region(kps[k], magnification);
  const AffineShape& s = shapes[k];
  return {cv::Point2d(kps[k].pt.x, kps[k].pt.y), cv::Matx22d(s.a, s.b, s.b, s.c)};
}

void check_shapes(const std::vector<cv::KeyPoint>& kps, const std::vector<AffineShape>& shapes, const char* which) {
  if (!shapes.empty() && shapes.size() != kps.size())
    throw std::invalid_argument(std::string("region_pairs: ") + std::to_string(shapes.size()) + " affine shapes for " +
                                std::to_string(kps.size()) + " keypoints of image " + which);
}

constexpr double kPi = 3.14159265358979323846;

// Largest semi-axis of the ellipse: 1 / sqrt(smallest eigenvalue of M).
double max_semi_axis(const Ellipse& e) {
  const double a = e.M(0, 0), b = e.M(0, 1), c = e.M(1, 1);
  const double lmin = 0.5 * (a + c - std::hypot(a - c, 2 * b));
  return lmin > 0 ? 1.0 / std::sqrt(lmin) : std::numeric_limits<double>::infinity();
}

// Area of the intersection of two discs (radii r1, r2, centres d apart).
double lens_area(double r1, double r2, double d) {
  if (d >= r1 + r2) return 0;
  const double rmin = std::min(r1, r2);
  if (d <= std::fabs(r1 - r2)) return kPi * rmin * rmin;
  auto clamp1 = [](double x) { return std::max(-1.0, std::min(1.0, x)); };
  const double a1 = std::acos(clamp1((d * d + r1 * r1 - r2 * r2) / (2 * d * r1)));
  const double a2 = std::acos(clamp1((d * d + r2 * r2 - r1 * r1) / (2 * d * r2)));
  const double k = (-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2);
  return r1 * r1 * a1 + r2 * r2 * a2 - 0.5 * std::sqrt(std::max(0.0, k));
}

// The inverse of an ellipse's matrix (the quadratic form of its support
// function: the ellipse's extent along a unit vector n from its centre is
// sqrt(n^T M^-1 n)), kept per region for the overlap bound.
struct Support {
  double s00, s01, s11;
};
Support support_of(const Ellipse& e) {
  const cv::Matx22d S = e.M.inv();
  return {S(0, 0), 0.5 * (S(0, 1) + S(1, 0)), S(1, 1)};
}

// Share of an ellipse's area on the side n.(x - c) <= u s of a line, with s
// its extent along the unit normal n: an affine map takes the ellipse to the
// unit disc and the line to x = u, so it is the unit disc's share left of
// x = u, (pi - acos(u) + u sqrt(1 - u^2)) / pi.
double share_below(double u) {
  if (u >= 1) return 1;
  if (u <= -1) return 0;
  return (kPi - std::acos(u) + u * std::sqrt(1 - u * u)) / kPi;
}

// Margin of the bound: the exact intersection is accurate to ~1e-9 relative
// (geometry2d.hpp) and the bound's own rounding is far below that, so a pair
// is rejected only when its bound clears the threshold by 1e-7: a pair the
// bound rejects has an exact overlap error at or above the threshold, and
// every other pair is computed exactly as without the bound.
constexpr double kBoundMargin = 1e-7;

}  // namespace

RegionPairs region_pairs(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b, const cv::Matx33d& H,
                         cv::Size size_a, cv::Size size_b, const RepeatabilityOptions& opt,
                         const std::vector<AffineShape>& shapes_a, const std::vector<AffineShape>& shapes_b) {
  check_shapes(a, shapes_a, "A");
  check_shapes(b, shapes_b, "B");
  RegionPairs out;
  const cv::Matx33d Hinv = H.inv();
  std::vector<Ellipse> ra, rb_in_a;  // common-part regions, in the frame of image A
  for (size_t i = 0; i < a.size(); ++i) {
    const Ellipse e = region_of(a, shapes_a, i, opt.magnification);
    if (!bbox_inside(e, size_a)) continue;
    if (opt.common_part == RepeatabilityOptions::CommonPart::Vgg && !bbox_inside(map_ellipse(e, H), size_b)) continue;
    ra.push_back(e);
    out.ia.push_back(static_cast<int>(i));
  }
  for (size_t j = 0; j < b.size(); ++j) {
    const Ellipse e = region_of(b, shapes_b, j, opt.magnification);
    if (opt.common_part == RepeatabilityOptions::CommonPart::Vgg && !bbox_inside(e, size_b)) continue;
    const Ellipse p = map_ellipse(e, Hinv);
    if (!bbox_inside(p, size_a)) continue;
    rb_in_a.push_back(p);
    out.ib.push_back(static_cast<int>(j));
  }
  std::vector<cv::Point2d> centres_b;
  centres_b.reserve(rb_in_a.size());
  for (const auto& e : rb_in_a) centres_b.push_back(e.c);
  Grid grid(centres_b, 32.0);
  // What the candidate tests read of region B, in the grid's cell order (read
  // sequentially by the queries): its area and, for the overlap bound, its
  // support function.
  struct BData {
    double area;
    Support sup;
    double rho;  // largest semi-axis
  };
  std::vector<BData> bdata;
  bdata.reserve(rb_in_a.size());
  for (const int j : grid.items()) {
    const Ellipse& e = rb_in_a[j];
    if (opt.overlap_bound) bdata.push_back({ellipse_area(e), support_of(e), max_semi_axis(e)});
    else bdata.push_back({ellipse_area(e), Support{0, 0, 0}, 0.0});
  }
  const double min_ratio = 1.0 - opt.overlap_threshold;  // IoU <= min(area)/max(area)
  for (size_t i = 0; i < ra.size(); ++i) {
    const double r_eq = ellipse_equivalent_radius(ra[i]);
    const double fac = opt.normalised_radius > 0 ? opt.normalised_radius / r_eq : 1.0;
    const Ellipse na = scale_shape(ra[i], fac);
    const double area_a = ellipse_area(ra[i]);
    const Support sup_a = opt.overlap_bound ? support_of(ra[i]) : Support{0, 0, 0};
    const double rho_a = opt.overlap_bound ? max_semi_axis(ra[i]) : 0.0;
    grid.query_sorted(ra[i].c, opt.candidate_radius * r_eq, [&](int k) {
      const BData& bk = bdata[k];
      const double ratio = std::min(area_a, bk.area) / std::max(area_a, bk.area);
      if (ratio <= min_ratio) return;
      const int j = grid.item(k);
      if (opt.overlap_bound) {
        // With n the unit vector from A's centre to B's (d apart), A lies in
        // the half-plane n.(x - c_A) <= s_A (s its extent along n), so the
        // intersection is at most the part of B on that side,
        // n.(x - c_B) <= s_A - d; likewise at most the part of A where
        // n.(x - c_A) >= d - s_B; and at most the smaller area. The overlap
        // error 1 - I / (A + B - I), falling in I, is at least that at the
        // bound. All in the frame of the exact test, where both shapes are
        // scaled by fac about their own centres (extents times fac, areas
        // times fac^2, the centres' distance unchanged).
        const cv::Point2d& cb = grid.point(k);
        const double dx = cb.x - ra[i].c.x, dy = cb.y - ra[i].c.y;
        const double d2 = dx * dx + dy * dy;
        const double f2 = fac * fac, sa = area_a * f2, sb = bk.area * f2;
        double inter = std::min(sa, sb);
        if (d2 > 0) {
          const double d = std::sqrt(d2);
          const Support& q = bk.sup;
          const double ext_a =
              fac * std::sqrt((sup_a.s00 * dx * dx + 2 * sup_a.s01 * dx * dy + sup_a.s11 * dy * dy) / d2);
          const double ext_b = fac * std::sqrt((q.s00 * dx * dx + 2 * q.s01 * dx * dy + q.s11 * dy * dy) / d2);
          inter = std::min({inter, sb * share_below((ext_a - d) / ext_b), sa * share_below((ext_b - d) / ext_a)});
        }
        auto rejects = [&](double bound) {
          return 1.0 - bound / (sa + sb - bound) >= opt.overlap_threshold + kBoundMargin;
        };
        // Else the lens of the two circumscribed circles (the earlier bound,
        // tighter for some pairs of near-equal circles): every pair it
        // rejected is still rejected.
        if (rejects(inter) || rejects(std::min(inter, lens_area(rho_a * fac, bk.rho * fac, std::hypot(dx, dy))))) {
          ++out.bounded_pairs;
          return;
        }
      }
      ++out.candidate_pairs;
      const double err = overlap_error(na, scale_shape(rb_in_a[j], fac));
      if (err < opt.overlap_threshold) out.pairs.push_back({err, static_cast<int>(i), j});
    });
  }
  return out;
}

std::vector<std::pair<int, int>> one_to_one(const RegionPairs& rp) {
  std::vector<Pair> cand;
  for (const auto& p : rp.pairs) cand.push_back({p.error, p.i, p.j});
  std::vector<std::pair<int, int>> out;
  for (const auto& m : greedy_one_to_one(std::move(cand), rp.ia.size(), rp.ib.size())) out.emplace_back(m.i, m.j);
  return out;
}

RepeatabilityResult evaluate_repeatability(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b,
                                           const cv::Matx33d& H, cv::Size size_a, cv::Size size_b,
                                           const RepeatabilityOptions& opt, const std::vector<AffineShape>& shapes_a,
                                           const std::vector<AffineShape>& shapes_b) {
  RepeatabilityResult res;
  res.n_a = static_cast<int>(a.size());
  res.n_b = static_cast<int>(b.size());
  RegionPairs rp = region_pairs(a, b, H, size_a, size_b, opt, shapes_a, shapes_b);
  const std::vector<int>& ia = rp.ia;
  const std::vector<int>& ib = rp.ib;
  res.n_a_common = static_cast<int>(ia.size());
  res.n_b_common = static_cast<int>(ib.size());
  res.candidate_pairs = rp.candidate_pairs;
  res.bounded_pairs = rp.bounded_pairs;
  std::vector<Pair> cand;
  for (const auto& p : rp.pairs) cand.push_back({p.error, p.i, p.j});
  const auto matched = greedy_one_to_one(std::move(cand), ia.size(), ib.size());
  res.correspondences = static_cast<int>(matched.size());
  const int min_n = std::min(res.n_a_common, res.n_b_common);
  res.repeatability = min_n > 0 ? static_cast<double>(res.correspondences) / min_n : kNaN;
  double sum_err = 0, sum_loc = 0;
  for (const auto& m : matched) {
    const int ka = ia[m.i], kb = ib[m.j];
    res.matches.emplace_back(ka, kb);
    sum_err += m.err;
    const cv::Point2d pa = apply_homography(H, cv::Point2d(a[ka].pt.x, a[ka].pt.y));
    sum_loc += std::hypot(pa.x - b[kb].pt.x, pa.y - b[kb].pt.y);
  }
  res.mean_overlap_error = matched.empty() ? kNaN : sum_err / matched.size();
  res.localisation_error = matched.empty() ? kNaN : sum_loc / matched.size();

  // ---- point version, in the frame of image B, over the same common part ----
  std::vector<cv::Point2d> pa_in_b, pb;
  for (int k : ia) pa_in_b.push_back(apply_homography(H, cv::Point2d(a[k].pt.x, a[k].pt.y)));
  for (int k : ib) pb.emplace_back(b[k].pt.x, b[k].pt.y);
  res.point_n_a = static_cast<int>(pa_in_b.size());
  res.point_n_b = static_cast<int>(pb.size());
  Grid pgrid(pb, std::max(4.0, 4 * opt.point_tolerance));
  std::vector<Pair> pc;
  for (size_t i = 0; i < pa_in_b.size(); ++i)
    pgrid.query(pa_in_b[i], opt.point_tolerance, [&](int j) {
      pc.push_back({std::hypot(pa_in_b[i].x - pb[j].x, pa_in_b[i].y - pb[j].y), static_cast<int>(i), j});
    });
  const auto pm = greedy_one_to_one(std::move(pc), pa_in_b.size(), pb.size());
  res.point_correspondences = static_cast<int>(pm.size());
  const int pmin = std::min(res.point_n_a, res.point_n_b);
  res.point_repeatability = pmin > 0 ? static_cast<double>(pm.size()) / pmin : kNaN;
  double sd = 0;
  for (const auto& m : pm) sd += m.err;
  res.point_localisation_error = pm.empty() ? kNaN : sd / pm.size();
  return res;
}

}  // namespace fb
