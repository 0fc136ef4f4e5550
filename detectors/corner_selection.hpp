#pragma once
// Corner selection shared by `harris` and `harris.opencv`, so that the two
// differ only in how the response R is computed: thresholding (absolute,
// relative to the maximum, or the N strongest), 8-neighbourhood non-maximum
// suppression, and optional subpixel refinement by a quadratic fit of R over
// the 3x3 neighbourhood.
#include <opencv2/core.hpp>
#include <vector>

#include "harness/core/options.hpp"

namespace fb {

struct CornerSelection {
  enum class Mode { Absolute, Relative, TopN };
  Mode mode = Mode::Relative;
  double threshold = 0.01;  // Absolute: R > threshold; Relative: R > threshold * max(R)
  int top_n = 1000;         // TopN: the N strongest local maxima with R > 0
  bool subpixel = true;
  int border = 3;     // pixels at the image border that never hold a corner
  float size = 12.f;  // keypoint diameter reported for every corner (px)
};

// threshold_mode, threshold, top_n and subpixel, bound to CornerSelection
// (border and size are set by each detector from its own parameters).
const ParamBinding<CornerSelection>& corner_selection_params();
// Rejects settings that do not apply to the chosen mode (threshold with top-n, top_n otherwise).
void check_corner_selection_params(const ParamSet& p, const std::string& path);

// The scale-normalised Harris response of a CV_32F image in [0, 1], or of a
// CV_8U image taken as convertTo(CV_32F, 1 / 255) gives it
// (detectors/harris.cpp): R = det(A) - alpha trace(A)^2 with Gaussian
// derivatives of sigma_d (times sigma_d) and a Gaussian window of sigma_i.
cv::Mat harris_response(const cv::Mat& img01, double sigma_d, double sigma_i, double alpha);
// The same into `R` (reallocated only when its size or type differs: a
// caller that keeps R allocates nothing large in a steady state).
void harris_response(const cv::Mat& img01, double sigma_d, double sigma_i, double alpha, cv::Mat& R);
// The same response (CV_32F image only) computed with cv::sepFilter2D in
// strips: the path harris_response takes where its AVX2 one does not apply,
// and the reference its tests compare that one with.
cv::Mat harris_response_opencv(const cv::Mat& img01, double sigma_d, double sigma_i, double alpha);

// harris-laplace's scale-normalised Laplacian |scale (Lxx + Lyy)| of
// GaussianBlur(img01, blur) (detectors/harris_laplace.cpp), written into `log`
// (sized as img01) only in the cell x cell squares whose flag is set in
// `need` (row-major over the grid of cells); the other pixels are left
// unset. Each value equals that of the whole-plane computation.
void laplacian_in_cells(const cv::Mat& img01, double blur, double scale, const std::vector<unsigned char>& need,
                        int cell, cv::Mat& log);

// R: CV_32F response map. Returns keypoints (response = R at the maximum).
std::vector<cv::KeyPoint> select_corners(const cv::Mat& R, const CornerSelection& sel);

}  // namespace fb
