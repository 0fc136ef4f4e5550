// `harris`: native Harris & Stephens corner detector with Gaussian windows.
//
// C. Harris and M. Stephens, "A combined corner and edge detector", Alvey
// Vision Conference, 1988; as presented in C. Schmid's "Instance-level
// recognition" slides (seed 001): gradients by Gaussian derivatives of scale
// sigma_d, the second-moment matrix
//   A = G(sigma_i) * [Ix^2  IxIy; IxIy  Iy^2],
// and the cornerness R = det(A) - alpha * trace(A)^2, alpha in [0.04, 0.06].
// Corners are 8-neighbourhood maxima of R above a threshold (absolute,
// relative to the maximum, or the top N), optionally refined to subpixel.
//
// Conventions: intensities are scaled to [0, 1] and derivatives are
// scale-normalised (multiplied by sigma_d), so absolute thresholds do not
// depend on the bit depth or on sigma_d. Harris has no scale: every keypoint
// gets the fixed diameter 2 * region_scale * sigma_i (the extent of the
// integration window), which the region-overlap repeatability uses.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "detectors/corner_selection.hpp"
#include "detectors/detector2d.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

struct HarrisOptions {
  double sigma_d = 1.0;
  double sigma_i = 2.0;
  double alpha = 0.04;
  double region_scale = 3.0;
  CornerSelection selection;
};

// The defaults above; ranges (inclusive) and docs here, once.
const ParamBinding<HarrisOptions>& harris_params() {
  static const auto b =
      ParamBinding<HarrisOptions>()
          .number("sigma_d", &HarrisOptions::sigma_d, 0.3, 10.0, "derivative scale sigma_d (px)")
          .number("sigma_i", &HarrisOptions::sigma_i, 0.5, 20.0,
                  "integration scale sigma_i of the Gaussian window (px)")
          .number("alpha", &HarrisOptions::alpha, 0.04, 0.06, "alpha in R = det(A) - alpha trace(A)^2")
          .number("region_scale", &HarrisOptions::region_scale, 0.5, 10.0,
                  "keypoint diameter = 2 * region_scale * sigma_i (px)")
          .nest(&HarrisOptions::selection, corner_selection_params());
  return b;
}

// Correlation kernel of the first Gaussian derivative, normalised so that it
// returns exactly 1 on the ramp I(x) = x.
cv::Mat derivative_kernel(double sigma, int r) {
  cv::Mat k(2 * r + 1, 1, CV_32F);
  double moment = 0;
  for (int i = -r; i <= r; ++i) {
    const double v = i * std::exp(-0.5 * i * i / (sigma * sigma));
    k.at<float>(i + r) = static_cast<float>(v);
    moment += v * i;
  }
  k /= moment;
  return k;
}

cv::Mat smoothing_kernel(double sigma, int r) {
  cv::Mat k(2 * r + 1, 1, CV_32F);
  double sum = 0;
  for (int i = -r; i <= r; ++i) {
    const double v = std::exp(-0.5 * i * i / (sigma * sigma));
    k.at<float>(i + r) = static_cast<float>(v);
    sum += v;
  }
  k /= sum;
  return k;
}

}  // namespace

namespace {

// The kernels of harris_response: the sigma_d-normalised Gaussian derivative
// kd and the Gaussian kg (radius rd = ceil(3 sigma_d)), the window ki (radius
// ri = ceil(3 sigma_i)).
struct HarrisKernels {
  cv::Mat kd, kg, ki;
  int rd = 0, ri = 0;
  HarrisKernels(double sigma_d, double sigma_i) {
    rd = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_d)));
    ri = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_i)));
    kd = derivative_kernel(sigma_d, rd);
    kg = smoothing_kernel(sigma_d, rd);
    kd *= static_cast<float>(sigma_d);  // scale normalisation
    ki = smoothing_kernel(sigma_i, ri);
  }
};

// The response with OpenCV's separable filters (cv::sepFilter2D, whole-image
// BORDER_REFLECT_101 semantics) on a CV_32F image: the reference the fast
// path below reproduces bit for bit, and the path taken where that one is not
// compiled in or the CPU lacks AVX2/FMA.
void response_opencv(const cv::Mat& img, const HarrisKernels& k, float a32, cv::Mat& R) {
  const int ri = k.ri;
  // Horizontal strips with a halo of the integration radius keep the working
  // set in cache. Filtering an ROI reads the parent image beyond it (OpenCV
  // extrapolates only at the true image border), so the derivatives of the
  // strip and its halo rows are those of the whole image, and the integration
  // smooths only the strip's own rows (an ROI of the product planes, reading
  // their halo rows from the parent): the result is the same as filtering the
  // whole image at once, with no smoothing spent on halo rows. The strips'
  // three planes are kept within ~768 KiB (a core's L2 cache), at least 48 rows.
  const int strip = std::max({48, 4 * ri, (768 << 10) / (12 * std::max(1, img.cols)) - 2 * ri});
  // This thread's planes, allocated once at the tallest strip's height; each
  // strip uses headers of its own height on that memory (not ROIs: a ROI
  // would let the filters read the rows below it instead of extrapolating at
  // the strip's end).
  thread_local cv::Mat pxx, pxy, pyy;
  const int hmax = std::min(img.rows, strip + 2 * ri);
  for (cv::Mat* m : {&pxx, &pxy, &pyy}) m->create(hmax, img.cols, CV_32F);
  for (int y0 = 0; y0 < img.rows; y0 += strip) {
    const int y1 = std::min(img.rows, y0 + strip);
    const int h0 = std::max(0, y0 - ri), h1 = std::min(img.rows, y1 + ri);
    const cv::Mat src = img.rowRange(h0, h1);
    auto plane = [&](cv::Mat& m) { return cv::Mat(h1 - h0, img.cols, CV_32F, m.data, m.step); };
    cv::Mat xx = plane(pxx), xy = plane(pxy), yy = plane(pyy);
    // Ix into xx, Iy into yy, then the products in place: Ix^2, IxIy, Iy^2.
    cv::sepFilter2D(src, xx, CV_32F, k.kd, k.kg, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    cv::sepFilter2D(src, yy, CV_32F, k.kg, k.kd, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    for (int y = 0; y < xx.rows; ++y) {
      float* a = xx.ptr<float>(y);
      float* b = xy.ptr<float>(y);
      float* c = yy.ptr<float>(y);
      for (int x = 0; x < xx.cols; ++x) {
        const float px = a[x], py = c[x];
        a[x] = px * px;
        b[x] = px * py;
        c[x] = py * py;
      }
    }
    const cv::Range own(y0 - h0, y1 - h0);  // the strip's rows in its planes
    for (cv::Mat* m : {&xx, &xy, &yy})
      cv::sepFilter2D(m->rowRange(own), m->rowRange(own), CV_32F, k.ki, k.ki, cv::Point(-1, -1), 0,
                      cv::BORDER_REFLECT_101);
    for (int y = y0; y < y1; ++y) {
      const float* a = xx.ptr<float>(y - h0);
      const float* b = xy.ptr<float>(y - h0);
      const float* c = yy.ptr<float>(y - h0);
      float* r = R.ptr<float>(y);
      for (int x = 0; x < img.cols; ++x) {
        const float tr = a[x] + c[x];
        r[x] = a[x] * c[x] - b[x] * b[x] - a32 * tr * tr;
      }
    }
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FB_HARRIS_AVX2 1
#define FB_AVX2 __attribute__((target("avx2,fma")))

// The fast path: the same separable filters, streamed row by row through
// ring buffers (one pass over the image, a working set of (2 (2 rd + 1) +
// 3 (2 ri + 1)) rows: ~460 KiB at 2048 px with the defaults), with the
// products fused into the derivatives' column pass and the response into the
// window's column pass, 8 pixels at a time (AVX2). Every output is the same
// sequence of IEEE operations as OpenCV 4's float filters with AVX2 use (a
// row filter is the plain chain s = fma(x[k], k[k], s) over all taps from
// s = 0, whatever the kernel's symmetry; a symmetric column filter is s =
// fma(S[0], k[0], 0), then s = fma(S[k] + S[-k], k[k], s); an antisymmetric
// one s = fma(S[k] - S[-k], k[k], s) from 0), and the products and response
// are those of response_opencv (this file is compiled with
// -ffp-contract=off, so that no mul + add below is fused): the results are
// bit-identical (test Harris.FastPathIsOpenCvsFiltersBitForBit).

// Widths are padded to a multiple of 32 (four vectors): every loop below
// works on blocks of four (or two) vectors, so that each kernel broadcast and
// each row pointer it loads serves several vectors.
constexpr int kBlock = 32;

// out[x] = the tap chain over ext[x .. x + n - 1], for x < width (a multiple of kBlock).
FB_AVX2 void row_filter(const float* ext, const float* k, int n, float* out, int width) {
  const __m256 zero = _mm256_setzero_ps();
  for (int x = 0; x < width; x += kBlock) {
    const float* s = ext + x;
    __m256 a0 = zero, a1 = zero, a2 = zero, a3 = zero;
    for (int i = 0; i < n; ++i) {
      const __m256 ki = _mm256_set1_ps(k[i]);
      a0 = _mm256_fmadd_ps(_mm256_loadu_ps(s + i), ki, a0);
      a1 = _mm256_fmadd_ps(_mm256_loadu_ps(s + i + 8), ki, a1);
      a2 = _mm256_fmadd_ps(_mm256_loadu_ps(s + i + 16), ki, a2);
      a3 = _mm256_fmadd_ps(_mm256_loadu_ps(s + i + 24), ki, a3);
    }
    _mm256_storeu_ps(out + x, a0);
    _mm256_storeu_ps(out + x + 8, a1);
    _mm256_storeu_ps(out + x + 16, a2);
    _mm256_storeu_ps(out + x + 24, a3);
  }
}

// Two row filters of the same length over one extended row.
FB_AVX2 void row_filter2(const float* ext, const float* ka, const float* kb, int n, float* oa, float* ob, int width) {
  const __m256 zero = _mm256_setzero_ps();
  for (int x = 0; x < width; x += 16) {
    const float* s = ext + x;
    __m256 a0 = zero, a1 = zero, b0 = zero, b1 = zero;
    for (int i = 0; i < n; ++i) {
      const __m256 v0 = _mm256_loadu_ps(s + i), v1 = _mm256_loadu_ps(s + i + 8);
      const __m256 kai = _mm256_set1_ps(ka[i]), kbi = _mm256_set1_ps(kb[i]);
      a0 = _mm256_fmadd_ps(v0, kai, a0);
      a1 = _mm256_fmadd_ps(v1, kai, a1);
      b0 = _mm256_fmadd_ps(v0, kbi, b0);
      b1 = _mm256_fmadd_ps(v1, kbi, b1);
    }
    _mm256_storeu_ps(oa + x, a0);
    _mm256_storeu_ps(oa + x + 8, a1);
    _mm256_storeu_ps(ob + x, b0);
    _mm256_storeu_ps(ob + x + 8, b1);
  }
}

// Ix = the symmetric column filter kg over the kd-filtered rows X[-r..r], Iy
// = the antisymmetric column filter kd over the kg-filtered rows G[-r..r]
// (kernels given at their centre), and the products Ix^2, IxIy, Iy^2.
FB_AVX2 void derivative_columns(const float* const* X, const float* const* G, const float* kg, const float* kd, int r,
                                float* xx, float* xy, float* yy, int width) {
  const __m256 zero = _mm256_setzero_ps();
  for (int x = 0; x < width; x += 16) {
    const __m256 g0 = _mm256_set1_ps(kg[0]);
    __m256 ix0 = _mm256_fmadd_ps(_mm256_loadu_ps(X[0] + x), g0, zero);
    __m256 ix1 = _mm256_fmadd_ps(_mm256_loadu_ps(X[0] + x + 8), g0, zero);
    __m256 iy0 = zero, iy1 = zero;
    for (int k = 1; k <= r; ++k) {
      const float *xp = X[k] + x, *xm = X[-k] + x, *gp = G[k] + x, *gm = G[-k] + x;
      const __m256 gk = _mm256_set1_ps(kg[k]), dk = _mm256_set1_ps(kd[k]);
      ix0 = _mm256_fmadd_ps(_mm256_add_ps(_mm256_loadu_ps(xp), _mm256_loadu_ps(xm)), gk, ix0);
      ix1 = _mm256_fmadd_ps(_mm256_add_ps(_mm256_loadu_ps(xp + 8), _mm256_loadu_ps(xm + 8)), gk, ix1);
      iy0 = _mm256_fmadd_ps(_mm256_sub_ps(_mm256_loadu_ps(gp), _mm256_loadu_ps(gm)), dk, iy0);
      iy1 = _mm256_fmadd_ps(_mm256_sub_ps(_mm256_loadu_ps(gp + 8), _mm256_loadu_ps(gm + 8)), dk, iy1);
    }
    _mm256_storeu_ps(xx + x, _mm256_mul_ps(ix0, ix0));
    _mm256_storeu_ps(xx + x + 8, _mm256_mul_ps(ix1, ix1));
    _mm256_storeu_ps(xy + x, _mm256_mul_ps(ix0, iy0));
    _mm256_storeu_ps(xy + x + 8, _mm256_mul_ps(ix1, iy1));
    _mm256_storeu_ps(yy + x, _mm256_mul_ps(iy0, iy0));
    _mm256_storeu_ps(yy + x + 8, _mm256_mul_ps(iy1, iy1));
  }
}

FB_AVX2 inline __m256 response8(__m256 a, __m256 b, __m256 c, __m256 al) {
  const __m256 tr = _mm256_add_ps(a, c);
  return _mm256_sub_ps(_mm256_sub_ps(_mm256_mul_ps(a, c), _mm256_mul_ps(b, b)),
                       _mm256_mul_ps(_mm256_mul_ps(al, tr), tr));
}

// The window's symmetric column filter over the three filtered product rings
// A, B, C (rows at the offsets O[-r..r] in each), then R = a c - b^2 - alpha
// (a + c)^2, for x < cols.
FB_AVX2 void window_columns_response(const float* A, const float* B, const float* C, const ptrdiff_t* O,
                                     const float* ki, int r, float alpha, float* R, int cols) {
  const __m256 al = _mm256_set1_ps(alpha), zero = _mm256_setzero_ps(), k0 = _mm256_set1_ps(ki[0]);
  for (int x = 0; x < cols; x += 16) {
    const ptrdiff_t o0 = O[0] + x;
    __m256 a0 = _mm256_fmadd_ps(_mm256_loadu_ps(A + o0), k0, zero);
    __m256 a1 = _mm256_fmadd_ps(_mm256_loadu_ps(A + o0 + 8), k0, zero);
    __m256 b0 = _mm256_fmadd_ps(_mm256_loadu_ps(B + o0), k0, zero);
    __m256 b1 = _mm256_fmadd_ps(_mm256_loadu_ps(B + o0 + 8), k0, zero);
    __m256 c0 = _mm256_fmadd_ps(_mm256_loadu_ps(C + o0), k0, zero);
    __m256 c1 = _mm256_fmadd_ps(_mm256_loadu_ps(C + o0 + 8), k0, zero);
    for (int i = 1; i <= r; ++i) {
      const ptrdiff_t p = O[i] + x, m = O[-i] + x;
      const __m256 kk = _mm256_set1_ps(ki[i]);
      a0 = _mm256_fmadd_ps(_mm256_add_ps(_mm256_loadu_ps(A + p), _mm256_loadu_ps(A + m)), kk, a0);
      a1 = _mm256_fmadd_ps(_mm256_add_ps(_mm256_loadu_ps(A + p + 8), _mm256_loadu_ps(A + m + 8)), kk, a1);
      b0 = _mm256_fmadd_ps(_mm256_add_ps(_mm256_loadu_ps(B + p), _mm256_loadu_ps(B + m)), kk, b0);
      b1 = _mm256_fmadd_ps(_mm256_add_ps(_mm256_loadu_ps(B + p + 8), _mm256_loadu_ps(B + m + 8)), kk, b1);
      c0 = _mm256_fmadd_ps(_mm256_add_ps(_mm256_loadu_ps(C + p), _mm256_loadu_ps(C + m)), kk, c0);
      c1 = _mm256_fmadd_ps(_mm256_add_ps(_mm256_loadu_ps(C + p + 8), _mm256_loadu_ps(C + m + 8)), kk, c1);
    }
    const __m256 v0 = response8(a0, b0, c0, al), v1 = response8(a1, b1, c1, al);
    if (x + 16 <= cols) {
      _mm256_storeu_ps(R + x, v0);
      _mm256_storeu_ps(R + x + 8, v1);
    } else {
      alignas(32) float last[16];
      _mm256_store_ps(last, v0);
      _mm256_store_ps(last + 8, v1);
      std::copy(last, last + (cols - x), R + x);
    }
  }
}

bool fast_path_available() {
  // OpenCV's filters take their AVX2 (FMA) code path exactly when it reports
  // both (not cached: cv::setUseOptimized(false) turns them off at run time);
  // otherwise they compute without FMA and response_opencv is used.
  return cv::checkHardwareSupport(CV_CPU_AVX2) && cv::checkHardwareSupport(CV_CPU_FMA3);
}

// This thread's buffers, kept from call to call (grown, never shrunk).
struct StreamBuffers {
  std::vector<float> mem;
  std::vector<const float*> ptrs;
  std::vector<ptrdiff_t> offsets;
  std::vector<int> btab;
};

// img: CV_32FC1 (scale 1) or CV_8UC1 (each pixel becomes float(v) * scale,
// as convertTo(CV_32F, scale) computes it).
void response_stream(const cv::Mat& img, float scale, const HarrisKernels& kn, float a32, cv::Mat& R) {
  const int rows = img.rows, cols = img.cols, rd = kn.rd, ri = kn.ri;
  const int nd = 2 * rd + 1, np = 2 * ri + 1;
  const int wpad = (cols + kBlock - 1) / kBlock * kBlock;  // the padded width
  // Ring rows are wpad + 16 floats apart: a stride of a multiple of 4 KiB (at
  // 1024 or 2048 px) would put every row of a column pass in the same L1 set.
  const int rstride = wpad + 16;
  const int estride = wpad + 2 * std::max(rd, ri) + kBlock;  // room for every read of the last block
  thread_local StreamBuffers buf;
  const size_t need = static_cast<size_t>(estride) * 4 + static_cast<size_t>(rstride) * (2 * nd + 3 * np);
  if (buf.mem.size() < need) buf.mem.assign(need, 0.f);                  // zeroed once: padding reads stay finite
  float* ext = buf.mem.data();                                           // the image row, extended by rd each side
  float* ep[3] = {ext + estride, ext + 2 * estride, ext + 3 * estride};  // product rows, extended by ri
  float* dX = ext + 4 * estride;  // nd kd-filtered image rows, then nd kg-filtered ones
  float* dG = dX + static_cast<size_t>(rstride) * nd;
  float* P[3];  // np window-filtered rows of each product
  P[0] = dG + static_cast<size_t>(rstride) * nd;
  P[1] = P[0] + static_cast<size_t>(rstride) * np;
  P[2] = P[1] + static_cast<size_t>(rstride) * np;
  // Column indices of the extended rows' borders (BORDER_REFLECT_101).
  buf.btab.resize(static_cast<size_t>(2 * (rd + ri)));
  int* bd = buf.btab.data();
  int* bi = bd + 2 * rd;
  for (int i = 0; i < rd; ++i) {
    bd[i] = cv::borderInterpolate(i - rd, cols, cv::BORDER_REFLECT_101);
    bd[rd + i] = cv::borderInterpolate(cols + i, cols, cv::BORDER_REFLECT_101);
  }
  for (int i = 0; i < ri; ++i) {
    bi[i] = cv::borderInterpolate(i - ri, cols, cv::BORDER_REFLECT_101);
    bi[ri + i] = cv::borderInterpolate(cols + i, cols, cv::BORDER_REFLECT_101);
  }
  auto extend = [cols](float* e, int r, const int* tab) {  // e: the row at index r
    for (int i = 0; i < r; ++i) {
      e[i] = e[r + tab[i]];
      e[r + cols + i] = e[r + tab[r + i]];
    }
  };
  buf.ptrs.resize(static_cast<size_t>(2 * nd));
  buf.offsets.resize(static_cast<size_t>(np));
  const float** X = buf.ptrs.data();
  const float** G = X + nd;
  ptrdiff_t* O = buf.offsets.data();  // the window's rows, as offsets in each product's ring
  const float* kd = kn.kd.ptr<float>();
  const float* kg = kn.kg.ptr<float>();
  const float* ki = kn.ki.ptr<float>();
  auto reflect = [rows](int j) { return cv::borderInterpolate(j, rows, cv::BORDER_REFLECT_101); };

  int next_d = 0, next_p = 0;  // the next image row to row-filter, the next product row
  auto image_row = [&](int j) {
    float* e = ext + rd;
    if (img.depth() == CV_8U) {
      const uchar* s = img.ptr<uchar>(j);
      for (int x = 0; x < cols; ++x) e[x] = static_cast<float>(s[x]) * scale;
    } else {
      std::copy(img.ptr<float>(j), img.ptr<float>(j) + cols, e);
    }
    extend(ext, rd, bd);
    const size_t slot = static_cast<size_t>(j % nd) * rstride;
    row_filter2(ext, kd, kg, nd, dX + slot, dG + slot, wpad);
  };
  auto product_row = [&](int j) {
    for (const int last = std::min(rows - 1, j + rd); next_d <= last;) image_row(next_d++);
    for (int k = -rd; k <= rd; ++k) {
      const size_t slot = static_cast<size_t>(reflect(j + k) % nd) * rstride;
      X[k + rd] = dX + slot;
      G[k + rd] = dG + slot;
    }
    derivative_columns(X + rd, G + rd, kg + rd, kd + rd, rd, ep[0] + ri, ep[1] + ri, ep[2] + ri, wpad);
    const size_t slot = static_cast<size_t>(j % np) * rstride;
    for (int c = 0; c < 3; ++c) {
      extend(ep[c], ri, bi);
      row_filter(ep[c], ki, np, P[c] + slot, wpad);
    }
  };
  for (int y = 0; y < rows; ++y) {
    for (const int last = std::min(rows - 1, y + ri); next_p <= last;) product_row(next_p++);
    for (int k = -ri; k <= ri; ++k) O[k + ri] = static_cast<ptrdiff_t>(reflect(y + k) % np) * rstride;
    window_columns_response(P[0], P[1], P[2], O + ri, ki + ri, ri, a32, R.ptr<float>(y), cols);
  }
}
#endif

}  // namespace

void harris_response(const cv::Mat& img, double sigma_d, double sigma_i, double alpha, cv::Mat& R) {
  expects(img.type() == CV_32FC1 || img.type() == CV_8UC1, "harris_response: the image is not CV_32F or CV_8U");
  const HarrisKernels k(sigma_d, sigma_i);
  const float a32 = static_cast<float>(alpha);
  R.create(img.size(), CV_32F);
  if (img.empty()) return;
#ifdef FB_HARRIS_AVX2
  // Kernels of 7 taps or more: OpenCV filters shorter ones with other code.
  if (k.rd >= 3 && k.ri >= 3 && fast_path_available()) {
    response_stream(img, img.depth() == CV_8U ? static_cast<float>(1.0 / 255.0) : 1.f, k, a32, R);
    return;
  }
#endif
  if (img.depth() == CV_8U) {
    thread_local cv::Mat img32;
    img.convertTo(img32, CV_32F, 1.0 / 255.0);
    response_opencv(img32, k, a32, R);
  } else {
    response_opencv(img, k, a32, R);
  }
}

cv::Mat harris_response(const cv::Mat& img, double sigma_d, double sigma_i, double alpha) {
  cv::Mat R;
  harris_response(img, sigma_d, sigma_i, alpha, R);
  return R;
}

cv::Mat harris_response_opencv(const cv::Mat& img, double sigma_d, double sigma_i, double alpha) {
  expects(img.type() == CV_32FC1, "harris_response_opencv: the image is not CV_32F");
  cv::Mat R(img.size(), CV_32F);
  if (!img.empty()) response_opencv(img, HarrisKernels(sigma_d, sigma_i), static_cast<float>(alpha), R);
  return R;
}

namespace {

class Harris final : public Detector2D {
 public:
  explicit Harris(HarrisOptions o) : o_(o) {}
  std::vector<cv::KeyPoint> find(const cv::Mat& gray8) const override {
    // This thread's response plane, reused by its next call. A CV_8U image
    // goes in as it is (harris_response scales it by 1/255 as convertTo would).
    thread_local cv::Mat R;
    harris_response(gray8, o_.sigma_d, o_.sigma_i, o_.alpha, R);
    return select_corners(R, o_.selection);
  }
  bool provides_scale() const override { return false; }
  bool provides_orientation() const override { return false; }

 private:
  HarrisOptions o_;
};

}  // namespace

void register_harris(Registry& r) {
  ComponentInfo info;
  info.name = "harris";
  info.doc = "Harris & Stephens corners with Gaussian derivative and integration windows (native)";
  info.origin = "native";
  info.params = harris_params().schema();
  info.check = check_corner_selection_params;
  r.add<Detector2D>(info, [](const ParamSet& p) {
    HarrisOptions o = harris_params().decode(p);
    o.selection.border = static_cast<int>(std::ceil(3.0 * std::max(o.sigma_d, o.sigma_i))) + 1;
    o.selection.size = static_cast<float>(2.0 * o.region_scale * o.sigma_i);
    return std::make_unique<Harris>(o);
  });
}

}  // namespace fb
