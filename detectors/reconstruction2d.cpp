// 2-D reconstruction (see detectors/reconstruction2d.hpp for the method and
// its deviations from Bellaire et al. 1998, section III).
#include "detectors/reconstruction2d.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace fb {

namespace {

const int kDx[8] = {1, 0, -1, 0, 1, -1, -1, 1}, kDy[8] = {0, 1, 0, -1, 1, 1, -1, -1};  // 4-neighbours first

void douglas_peucker(const std::vector<cv::Point2f>& p, int lo, int hi, double eps, std::vector<int>& out) {
  if (hi - lo < 2) return;
  const cv::Point2d a = p[lo], b = p[hi], d = b - a;
  const double L = std::hypot(d.x, d.y);
  double best = -1;
  int bi = -1;
  for (int i = lo + 1; i < hi; ++i) {
    const cv::Point2d q = cv::Point2d(p[i]) - a;
    const double dist = L > 1e-9 ? std::fabs(q.x * d.y - q.y * d.x) / L : std::hypot(q.x, q.y);
    if (dist > best) best = dist, bi = i;
  }
  if (best > eps) {
    douglas_peucker(p, lo, bi, eps, out);
    out.push_back(bi);
    douglas_peucker(p, bi, hi, eps, out);
  }
}

double bilinear(const cv::Mat& g, double x, double y) {
  x = std::max(0.0, std::min(x, g.cols - 1.001));
  y = std::max(0.0, std::min(y, g.rows - 1.001));
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  return (1 - fy) * ((1 - fx) * g.at<float>(y0, x0) + fx * g.at<float>(y0, x0 + 1)) +
         fy * ((1 - fx) * g.at<float>(y0 + 1, x0) + fx * g.at<float>(y0 + 1, x0 + 1));
}

double line_gradient(const cv::Mat& g, cv::Point2d p, cv::Point2d q) {
  const int n = std::max(2, static_cast<int>(std::ceil(cv::norm(q - p) / 0.5)));
  double s = 0;
  for (int i = 0; i <= n; ++i) {
    const cv::Point2d r = p + (q - p) * (double(i) / n);
    s += bilinear(g, r.x, r.y);
  }
  return s / (n + 1);
}

double cross(cv::Point2d a, cv::Point2d b) { return a.x * b.y - a.y * b.x; }

}  // namespace

bool fit_circle(const std::vector<cv::Point2f>& pts, cv::Point2d& centre, double& radius) {
  if (pts.size() < 3) return false;
  // x^2 + y^2 + D x + E y + F = 0, least squares (Kasa), centred for conditioning.
  cv::Point2d m(0, 0);
  for (const auto& p : pts) m += cv::Point2d(p);
  m *= 1.0 / pts.size();
  cv::Matx33d A = cv::Matx33d::zeros();
  cv::Vec3d b(0, 0, 0);
  for (const auto& p0 : pts) {
    const double x = p0.x - m.x, y = p0.y - m.y, z = -(x * x + y * y);
    const cv::Vec3d r(x, y, 1);
    A += r * r.t();
    b += r * z;
  }
  cv::Mat sm;
  if (!cv::solve(cv::Mat(A), cv::Mat(b), sm, cv::DECOMP_SVD)) return false;
  const cv::Vec3d s(sm.at<double>(0), sm.at<double>(1), sm.at<double>(2));
  centre = cv::Point2d(-s[0] / 2, -s[1] / 2);
  const double r2 = centre.x * centre.x + centre.y * centre.y - s[2];
  if (!(r2 > 0) || !std::isfinite(r2)) return false;
  radius = std::sqrt(r2);
  centre += m;
  return true;
}

Reconstruction reconstruct(const EdgeMap& e, const ReconstructionOptions& o) {
  Reconstruction rec;
  const cv::Mat& map = e.map;
  cv::Mat idx(map.size(), CV_32S, cv::Scalar(-1));
  for (size_t i = 0; i < e.points.size(); ++i) idx.at<int>(e.points[i].pixel) = static_cast<int>(i);
  auto on = [&](int x, int y) { return x >= 0 && y >= 0 && x < map.cols && y < map.rows && idx.at<int>(y, x) >= 0; };
  cv::Mat nb = cv::Mat::zeros(map.size(), CV_8U), visited = cv::Mat::zeros(map.size(), CV_8U);
  for (const auto& p : e.points)
    for (int k = 0; k < 8; ++k) nb.at<uchar>(p.pixel) += on(p.pixel.x + kDx[k], p.pixel.y + kDy[k]);
  auto trace = [&](cv::Point s) {
    std::vector<cv::Point> c{s};
    visited.at<uchar>(s) = 1;
    for (cv::Point cur = s;;) {
      bool moved = false;
      for (int k = 0; k < 8 && !moved; ++k) {
        const cv::Point q(cur.x + kDx[k], cur.y + kDy[k]);
        if (on(q.x, q.y) && !visited.at<uchar>(q)) {
          visited.at<uchar>(q) = 1;
          c.push_back(q);
          cur = q;
          moved = true;
        }
      }
      if (!moved) break;
    }
    if (static_cast<int>(c.size()) < o.min_chain) return;
    std::vector<cv::Point2f> pts;
    for (const auto& q : c) pts.push_back(e.points[idx.at<int>(q)].pt);
    const cv::Point d = c.back() - c.front();
    const bool closed = c.size() >= 8 && std::abs(d.x) <= 1 && std::abs(d.y) <= 1;
    rec.chains.push_back(std::move(pts));
    rec.closed.push_back(closed);
  };
  for (int pass = 0; pass < 3; ++pass)
    for (const auto& p : e.points) {
      const int n = nb.at<uchar>(p.pixel);
      if (visited.at<uchar>(p.pixel)) continue;
      if ((pass == 0 && n <= 1) || (pass == 1 && n >= 3) || pass == 2) trace(p.pixel);
    }

  for (size_t ci = 0; ci < rec.chains.size(); ++ci) {
    std::vector<cv::Point2f> pts = rec.chains[ci];
    const bool closed = rec.closed[ci];
    std::vector<int> v{0};
    if (closed) {
      pts.push_back(pts[0]);
      int far = 0;
      double fd = -1;
      for (size_t i = 0; i < pts.size(); ++i) {
        const double d = cv::norm(pts[i] - pts[0]);
        if (d > fd) fd = d, far = static_cast<int>(i);
      }
      douglas_peucker(pts, 0, far, o.epsilon, v);
      v.push_back(far);
      douglas_peucker(pts, far, static_cast<int>(pts.size()) - 1, o.epsilon, v);
    } else {
      douglas_peucker(pts, 0, static_cast<int>(pts.size()) - 1, o.epsilon, v);
    }
    v.push_back(static_cast<int>(pts.size()) - 1);
    rec.chains[ci] = pts;
    const size_t s0 = rec.segments.size();
    for (size_t k = 0; k + 1 < v.size(); ++k)
      if (v[k + 1] > v[k]) rec.segments.push_back({static_cast<int>(ci), v[k], v[k + 1], false});
    const size_t m = rec.segments.size() - s0;
    auto seg = [&](size_t k) -> ReconSegment& { return rec.segments[s0 + (k % m)]; };
    auto dir = [&](const ReconSegment& s) { return cv::Point2d(pts[s.last] - pts[s.first]); };
    auto turn = [&](const ReconSegment& a, const ReconSegment& b) {
      const cv::Point2d da = dir(a), db = dir(b);
      return std::atan2(cross(da, db), da.dot(db)) * 180 / M_PI;
    };
    const size_t npairs = closed ? m : (m ? m - 1 : 0);
    std::vector<double> turns(npairs);
    for (size_t k = 0; k < npairs; ++k) turns[k] = turn(seg(k), seg(k + 1));
    for (size_t k = 0; k < npairs && m >= 2; ++k) {
      ReconSegment &a = seg(k), &b = seg(k + 1);
      if (std::fabs(turns[k]) >= o.max_turn_deg) continue;
      if (a.last - a.first < o.min_segment || b.last - b.first < o.min_segment) continue;
      std::vector<cv::Point2f> arc(pts.begin() + a.first, pts.begin() + a.last + 1);
      arc.insert(arc.end(), pts.begin() + b.first + 1, pts.begin() + b.last + 1);
      cv::Point2d c;
      double r;
      if (!fit_circle(arc, c, r)) continue;
      const cv::Point2d test[4] = {pts[a.first], pts[(a.first + a.last) / 2], pts[(b.first + b.last) / 2], pts[b.last]};
      bool ok = true;
      const double tau = std::min(o.max_tau, o.kappa * r);  // the dynamic threshold (px)
      for (const auto& t : test)
        if (std::fabs(std::hypot(t.x - c.x, t.y - c.y) - r) > tau) ok = false;
      const cv::Point2d ma = (cv::Point2d(pts[a.first]) + cv::Point2d(pts[a.last])) * 0.5,
                        mb = (cv::Point2d(pts[b.first]) + cv::Point2d(pts[b.last])) * 0.5;
      if (cross(dir(a), c - ma) * cross(dir(b), c - mb) <= 0) ok = false;
      const double chord = cv::norm(test[3] - test[0]);
      const double sag = chord >= 2 * r ? r : r - std::sqrt(r * r - chord * chord / 4);
      if (sag < o.min_sagitta) ok = false;
      if (ok) a.curved = b.curved = true;
    }
    // Corners between straight segments (short segments between them, which
    // cut a rounded corner, are skipped), refined by the gradient maximum search.
    std::vector<size_t> longs;
    for (size_t k = 0; k < m; ++k)
      if (!seg(k).curved && seg(k).last - seg(k).first >= o.min_segment) longs.push_back(k);
    const size_t nl = longs.size();
    for (size_t q = 0; q + (closed ? 0 : 1) < nl && nl >= 2; ++q) {
      const size_t ka = longs[q], kb = longs[(q + 1) % nl];
      const size_t gap = (kb + m - ka - 1) % m;  // segments strictly between
      bool all_short = true;
      int between = 0;
      for (size_t g = 1; g <= gap; ++g) {
        const ReconSegment& sg = seg(ka + g);
        between += sg.last - sg.first;
        if (sg.curved) all_short = false;
      }
      if (!all_short || between > 2 * o.min_segment) continue;
      const ReconSegment &a = seg(ka), &b = seg(kb);
      if (std::fabs(turn(a, b)) < o.corner_deg) continue;
      const int mid = gap == 0 ? a.last
                               : (a.last + (b.first < a.last ? b.first + static_cast<int>(pts.size()) - 1 : b.first)) /
                                     2 % (static_cast<int>(pts.size()) - 1);
      const cv::Point2d pa = pts[a.first], pb = pts[b.last], v0 = pts[mid];
      auto energy = [&](cv::Point2d v) {
        return line_gradient(e.gradient, pa, v) + line_gradient(e.gradient, v, pb) +
               o.energy_k / (1 + cv::norm(v - v0));
      };
      cv::Point2d v = v0;
      double ev = energy(v);
      for (double h : {1.0, 0.5, 0.25})
        for (int step = 0; step < o.max_steps; ++step) {
          cv::Point2d best = v;
          double eb = ev;
          for (int d = 0; d < 8; ++d) {
            const cv::Point2d q = v + h * cv::Point2d(kDx[d], kDy[d]);
            const double eq = energy(q);
            if (eq > eb + 1e-9) eb = eq, best = q;
          }
          if (best == v) break;
          v = best;
          ev = eb;
        }
      rec.corners.push_back({v0, v});
    }
  }
  return rec;
}

}  // namespace fb
