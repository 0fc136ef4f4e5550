#include "harness/metrics/edges_eval.hpp"
#include "harness/core/errors.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace fb {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kInf = std::numeric_limits<int>::max();

struct HopcroftKarp {
  const std::vector<std::vector<int>>& adj;
  std::vector<int> pu, pv, dist;
  HopcroftKarp(const std::vector<std::vector<int>>& a, int nv) : adj(a), pu(a.size(), -1), pv(nv, -1), dist(a.size()) {}
  bool bfs() {
    std::queue<int> q;
    for (size_t u = 0; u < adj.size(); ++u) {
      dist[u] = pu[u] < 0 ? 0 : kInf;
      if (pu[u] < 0) q.push(static_cast<int>(u));
    }
    bool found = false;
    while (!q.empty()) {
      const int u = q.front();
      q.pop();
      for (int v : adj[u]) {
        const int w = pv[v];
        if (w < 0) found = true;
        else if (dist[w] == kInf) {
          dist[w] = dist[u] + 1;
          q.push(w);
        }
      }
    }
    return found;
  }
  bool dfs(int u) {
    for (int v : adj[u]) {
      const int w = pv[v];
      if (w < 0 || (dist[w] == dist[u] + 1 && dfs(w))) {
        pu[u] = v;
        pv[v] = u;
        return true;
      }
    }
    dist[u] = kInf;
    return false;
  }
  void run() {
    while (bfs())
      for (size_t u = 0; u < adj.size(); ++u)
        if (pu[u] < 0) dfs(static_cast<int>(u));
  }
};

}  // namespace

void thin_edges(cv::Mat& map) {
  cv::Mat img = map != 0;
  img /= 255;
  cv::Mat marker = cv::Mat::zeros(img.size(), CV_8U);
  for (bool changed = true; changed;) {
    changed = false;
    for (int iter = 0; iter < 2; ++iter) {
      marker.setTo(0);
      for (int y = 1; y + 1 < img.rows; ++y)
        for (int x = 1; x + 1 < img.cols; ++x) {
          if (!img.at<uchar>(y, x)) continue;
          const int p2 = img.at<uchar>(y - 1, x), p3 = img.at<uchar>(y - 1, x + 1), p4 = img.at<uchar>(y, x + 1),
                    p5 = img.at<uchar>(y + 1, x + 1), p6 = img.at<uchar>(y + 1, x), p7 = img.at<uchar>(y + 1, x - 1),
                    p8 = img.at<uchar>(y, x - 1), p9 = img.at<uchar>(y - 1, x - 1);
          const int C = ((!p2) & (p3 | p4)) + ((!p4) & (p5 | p6)) + ((!p6) & (p7 | p8)) + ((!p8) & (p9 | p2));
          const int N1 = (p9 | p2) + (p3 | p4) + (p5 | p6) + (p7 | p8);
          const int N2 = (p2 | p3) + (p4 | p5) + (p6 | p7) + (p8 | p9);
          const int N = std::min(N1, N2);
          const int m = iter == 0 ? ((p6 | p7 | !p9) & p8) : ((p2 | p3 | !p5) & p4);
          if (C == 1 && N >= 2 && N <= 3 && m == 0) marker.at<uchar>(y, x) = 1;
        }
      if (cv::countNonZero(marker)) {
        changed = true;
        img.setTo(0, marker);
      }
    }
  }
  map = img * 255;
}

EdgeMap thinned(const EdgeMap& e) {
  EdgeMap t = e;
  t.map = e.map.clone();
  thin_edges(t.map);
  prune_points(t);
  return t;
}

std::vector<std::pair<int, int>> match_within(const std::vector<cv::Point>& a, const std::vector<cv::Point>& b,
                                              double tol) {
  std::vector<std::pair<int, int>> out;
  if (a.empty() || b.empty()) return out;
  int maxx = 0, maxy = 0;
  for (const auto& p : b) maxx = std::max(maxx, p.x), maxy = std::max(maxy, p.y);
  cv::Mat idx(maxy + 1, maxx + 1, CV_32S, cv::Scalar(-1));
  for (size_t j = 0; j < b.size(); ++j) idx.at<int>(b[j]) = static_cast<int>(j);
  const int R = static_cast<int>(std::floor(tol));
  std::vector<cv::Point> offs;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx)
      if (dx * dx + dy * dy <= tol * tol + 1e-9) offs.emplace_back(dx, dy);
  std::stable_sort(offs.begin(), offs.end(), [](const cv::Point& p, const cv::Point& q) {
    return p.x * p.x + p.y * p.y < q.x * q.x + q.y * q.y;
  });
  // Candidates nearest first; the greedy start takes pairs in order of distance.
  std::vector<std::vector<int>> adj(a.size());
  struct Cand {
    int d2, i, j;
  };
  std::vector<Cand> cands;
  for (size_t i = 0; i < a.size(); ++i)
    for (const auto& o : offs) {
      const cv::Point q = a[i] + o;
      if (q.x < 0 || q.y < 0 || q.x > maxx || q.y > maxy) continue;
      const int j = idx.at<int>(q);
      if (j < 0) continue;
      adj[i].push_back(j);
      cands.push_back({o.x * o.x + o.y * o.y, static_cast<int>(i), j});
    }
  std::stable_sort(cands.begin(), cands.end(), [](const Cand& p, const Cand& q) { return p.d2 < q.d2; });
  HopcroftKarp hk(adj, static_cast<int>(b.size()));
  for (const auto& c : cands)
    if (hk.pu[c.i] < 0 && hk.pv[c.j] < 0) hk.pu[c.i] = c.j, hk.pv[c.j] = c.i;
  hk.run();
  for (size_t i = 0; i < a.size(); ++i)
    if (hk.pu[i] >= 0) out.emplace_back(static_cast<int>(i), hk.pu[i]);
  return out;
}

EdgeScore evaluate_edges(const EdgeMap& det_in, const cv::Mat& truth, const cv::Mat& foot, double tol, double alpha,
                         bool thin) {
  expects(truth.type() == CV_8U && det_in.map.size() == truth.size(),
          "evaluate_edges: the truth is not CV_8U of the edge map's size");
  const EdgeMap det = thin ? thinned(det_in) : det_in;
  EdgeScore s;
  std::vector<uchar> tclass;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x)
      if (truth.at<uchar>(y, x)) {
        s.true_pixels.emplace_back(x, y);
        tclass.push_back(truth.at<uchar>(y, x));
      }
  std::vector<cv::Point> dpix;
  for (const auto& p : det.points) dpix.push_back(p.pixel);
  s.pairs = match_within(dpix, s.true_pixels, tol);
  // Distance of every detection to the nearest true pixel, and that pixel's class.
  std::vector<double> ddist(dpix.size(), kNaN);
  std::vector<uchar> dclass(dpix.size(), 1);
  if (!s.true_pixels.empty()) {
    cv::Mat src = cv::Mat::ones(truth.size(), CV_8U), dt, dt5, labels;
    for (const auto& p : s.true_pixels) src.at<uchar>(p) = 0;
    cv::distanceTransform(src, dt, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    cv::distanceTransform(src, dt5, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    std::vector<uchar> label_class;
    for (size_t k = 0; k < s.true_pixels.size(); ++k) {
      const int l = labels.at<int>(s.true_pixels[k]);
      if (l >= static_cast<int>(label_class.size())) label_class.resize(l + 1, 1);
      label_class[l] = tclass[k];
    }
    for (size_t i = 0; i < dpix.size(); ++i) {
      ddist[i] = dt.at<float>(dpix[i]);
      const int l = labels.at<int>(dpix[i]);
      dclass[i] = l < static_cast<int>(label_class.size()) ? label_class[l] : 1;
    }
  }
  auto score = [&](int cls, EdgeClassScore& c) {  // cls 0: all
    auto in = [cls](uchar k) { return cls == 0 || k == cls; };
    for (uchar k : tclass) c.n_true += in(k);
    double fom = 0;
    for (size_t i = 0; i < dpix.size(); ++i)
      if (in(dclass[i])) {
        ++c.n_detected;
        if (std::isfinite(ddist[i])) fom += 1.0 / (1.0 + alpha * ddist[i] * ddist[i]);
      }
    double loc = 0;
    for (const auto& [i, j] : s.pairs) {
      if (in(dclass[i])) ++c.matched_detected;
      if (!in(tclass[j])) continue;
      ++c.matched_true;
      const cv::Point2f p = det.points[i].pt;
      const cv::Point t = s.true_pixels[j];
      if (!foot.empty()) {
        const cv::Vec4f f = foot.at<cv::Vec4f>(t);
        loc += std::fabs((p.x - f[0]) * f[2] + (p.y - f[1]) * f[3]);
      } else {
        loc += std::hypot(p.x - t.x, p.y - t.y);
      }
    }
    c.precision = c.n_detected ? double(c.matched_detected) / c.n_detected : kNaN;
    c.recall = c.n_true ? double(c.matched_true) / c.n_true : kNaN;
    c.f = std::isfinite(c.precision) && std::isfinite(c.recall) && c.precision + c.recall > 0
              ? 2 * c.precision * c.recall / (c.precision + c.recall)
              : (std::isfinite(c.precision) && std::isfinite(c.recall) ? 0.0 : kNaN);
    const long m = std::max(c.n_true, c.n_detected);
    c.fom = m ? fom / m : kNaN;
    c.localisation_error = c.matched_true ? loc / c.matched_true : kNaN;
  };
  score(0, s.all);
  score(2, s.iso);
  score(1, s.ord);
  return s;
}

}  // namespace fb
