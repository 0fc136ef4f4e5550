#include "detectors/corner_selection.hpp"

#include <algorithm>
#include <cmath>

#include "harness/core/errors.hpp"

namespace fb {

const ParamBinding<CornerSelection>& corner_selection_params() {
  using Mode = CornerSelection::Mode;
  static const auto b =
      ParamBinding<CornerSelection>()
          .choice("threshold_mode", &CornerSelection::mode,
                  EnumTable<Mode>{{"absolute", Mode::Absolute}, {"relative", Mode::Relative}, {"top-n", Mode::TopN}},
                  "absolute: R > threshold; relative: R > threshold * max R; top-n: the top_n strongest maxima")
          .number("threshold", &CornerSelection::threshold, 0.0, std::nullopt,
                  "response threshold (absolute value, or fraction of max R); not used with top-n")
          .integer("top_n", &CornerSelection::top_n, 1, 1000000, "number of corners kept with threshold_mode top-n")
          .flag("subpixel", &CornerSelection::subpixel,
                "refine each maximum by a quadratic fit of R over its 3x3 neighbourhood");
  return b;
}

void check_corner_selection_params(const ParamSet& p, const std::string& path) {
  const std::string mode = p.get_string("threshold_mode");
  if (mode == "top-n" && p.given("threshold"))
    throw InputError(path + ".threshold", "'threshold' does not apply with threshold_mode \"top-n\" (use top_n)");
  if (mode != "top-n" && p.given("top_n"))
    throw InputError(path + ".top_n", "'top_n' only applies with threshold_mode \"top-n\"");
}

std::vector<cv::KeyPoint> select_corners(const cv::Mat& R, const CornerSelection& sel) {
  expects(R.type() == CV_32F, "select_corners: the response map is not CV_32F");
  const int b = std::max(1, sel.border);
  std::vector<cv::KeyPoint> out;
  if (R.rows <= 2 * b || R.cols <= 2 * b) return out;

  float thr = 0.f;
  if (sel.mode == CornerSelection::Mode::Absolute) {
    thr = static_cast<float>(sel.threshold);
  } else if (sel.mode == CornerSelection::Mode::Relative) {
    double mx = 0;
    cv::minMaxLoc(R(cv::Rect(b, b, R.cols - 2 * b, R.rows - 2 * b)), nullptr, &mx);
    thr = static_cast<float>(sel.threshold * std::max(mx, 0.0));
  }
  // 8-neighbourhood maxima; plateaus are broken deterministically: strictly
  // greater than the neighbours before it in raster order, >= those after.
  for (int y = b; y < R.rows - b; ++y) {
    const float* up = R.ptr<float>(y - 1);
    const float* row = R.ptr<float>(y);
    const float* dn = R.ptr<float>(y + 1);
    for (int x = b; x < R.cols - b; ++x) {
      const float v = row[x];
      if (!(v > thr) || !(v > 0.f)) continue;
      if (!(v > up[x - 1] && v > up[x] && v > up[x + 1] && v > row[x - 1])) continue;
      if (!(v >= row[x + 1] && v >= dn[x - 1] && v >= dn[x] && v >= dn[x + 1])) continue;
      float fx = static_cast<float>(x), fy = static_cast<float>(y);
      if (sel.subpixel) {
        const double dx = 0.5 * (row[x + 1] - row[x - 1]);
        const double dy = 0.5 * (dn[x] - up[x]);
        const double dxx = row[x + 1] - 2.0 * v + row[x - 1];
        const double dyy = dn[x] - 2.0 * v + up[x];
        const double dxy = 0.25 * (dn[x + 1] - dn[x - 1] - up[x + 1] + up[x - 1]);
        const double det = dxx * dyy - dxy * dxy;
        if (det > 0 && dxx < 0) {  // a proper maximum of the fitted quadratic
          const double ox = -(dyy * dx - dxy * dy) / det;
          const double oy = -(dxx * dy - dxy * dx) / det;
          if (std::fabs(ox) <= 1.0 && std::fabs(oy) <= 1.0) {
            fx += static_cast<float>(ox);
            fy += static_cast<float>(oy);
          }
        }
      }
      out.emplace_back(cv::Point2f(fx, fy), sel.size, -1.f, v, 0, -1);
    }
  }
  if (sel.mode == CornerSelection::Mode::TopN && static_cast<int>(out.size()) > sel.top_n) {
    std::stable_sort(out.begin(), out.end(),
                     [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
    out.resize(static_cast<size_t>(sel.top_n));
  }
  return out;
}

}  // namespace fb
