#include "descriptors/matching.hpp"
#include "harness/core/errors.hpp"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <mutex>

extern "C" void openblas_set_num_threads(int);

namespace fb {
namespace {

constexpr int kBlock = 256;
constexpr float kInf = std::numeric_limits<float>::infinity();

void single_threaded_blas() {
  static std::once_flag once;
  std::call_once(once, [] { openblas_set_num_threads(1); });
}

std::vector<float> row_norms2(const cv::Mat& m) {
  std::vector<float> out(m.rows);
  for (int i = 0; i < m.rows; ++i) {
    const float* r = m.ptr<float>(i);
    double s = 0;
    for (int k = 0; k < m.cols; ++k) s += static_cast<double>(r[k]) * r[k];
    out[i] = static_cast<float>(s);
  }
  return out;
}

// Squared L2 distances of query rows [i0, i0 + n) to every train row, into d (n x m).
void l2_block(const cv::Mat& q, const cv::Mat& t, const std::vector<float>& qn, const std::vector<float>& tn, int i0,
              int n, std::vector<float>& d) {
  const int m = t.rows, k = q.cols;
  d.resize(static_cast<size_t>(n) * m);
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, n, m, k, -2.0f, q.ptr<float>(i0), static_cast<int>(q.step1()),
              t.ptr<float>(0), static_cast<int>(t.step1()), 0.0f, d.data(), m);
  for (int i = 0; i < n; ++i) {
    float* row = d.data() + static_cast<size_t>(i) * m;
    const float a = qn[i0 + i];
    for (int j = 0; j < m; ++j) row[j] = std::max(0.0f, row[j] + a + tn[j]);
  }
}

__attribute__((target("popcnt"))) int hamming_popcnt(const uint64_t* a, const uint64_t* b, int words) {
  int s = 0;
  for (int w = 0; w < words; ++w) s += __builtin_popcountll(a[w] ^ b[w]);
  return s;
}
int hamming_generic(const uint64_t* a, const uint64_t* b, int words) {
  int s = 0;
  for (int w = 0; w < words; ++w) s += __builtin_popcountll(a[w] ^ b[w]);
  return s;
}
using HammingFn = int (*)(const uint64_t*, const uint64_t*, int);
HammingFn hamming_fn() {
  static const HammingFn f = __builtin_cpu_supports("popcnt") ? hamming_popcnt : hamming_generic;
  return f;
}

// Binary rows padded to whole 64-bit words.
std::vector<uint64_t> pack(const cv::Mat& m, int& words) {
  words = (m.cols + 7) / 8;
  std::vector<uint64_t> out(static_cast<size_t>(m.rows) * words, 0);
  for (int i = 0; i < m.rows; ++i) std::memcpy(out.data() + static_cast<size_t>(i) * words, m.ptr<uchar>(i), m.cols);
  return out;
}

void check(const cv::Mat& q, const cv::Mat& t, DistanceType type) {
  if (q.cols != t.cols) precondition_failed("descriptor sizes differ");
  if (type == DistanceType::L2 && ((!q.empty() && q.type() != CV_32F) || (!t.empty() && t.type() != CV_32F)))
    precondition_failed("L2 matching needs CV_32F descriptors");
  if (type == DistanceType::Hamming && ((!q.empty() && q.type() != CV_8U) || (!t.empty() && t.type() != CV_8U)))
    precondition_failed("Hamming matching needs CV_8U descriptors");
}

}  // namespace

Knn2 knn2(const cv::Mat& query, const cv::Mat& train, DistanceType type) {
  Knn2 r;
  const int n = query.rows, m = train.rows;
  r.nn1.assign(n, -1);
  r.nn2.assign(n, -1);
  r.d1.assign(n, kInf);
  r.d2.assign(n, kInf);
  if (n == 0 || m == 0) return r;
  check(query, train, type);
  auto take = [&](int i, int j, float d) {
    if (d < r.d1[i]) {
      r.d2[i] = r.d1[i];
      r.nn2[i] = r.nn1[i];
      r.d1[i] = d;
      r.nn1[i] = j;
    } else if (d < r.d2[i]) {
      r.d2[i] = d;
      r.nn2[i] = j;
    }
  };
  if (type == DistanceType::L2) {
    single_threaded_blas();
    const cv::Mat q = query.isContinuous() ? query : query.clone();
    const cv::Mat t = train.isContinuous() ? train : train.clone();
    const auto qn = row_norms2(q), tn = row_norms2(t);
    std::vector<float> d;
    for (int i0 = 0; i0 < n; i0 += kBlock) {
      const int b = std::min(kBlock, n - i0);
      l2_block(q, t, qn, tn, i0, b, d);
      for (int i = 0; i < b; ++i) {
        const float* row = d.data() + static_cast<size_t>(i) * m;
        float b1 = kInf, b2 = kInf;
        int j1 = -1, j2 = -1;
        for (int j = 0; j < m; ++j) {
          const float v = row[j];
          if (v < b2) {
            if (v < b1) {
              b2 = b1;
              j2 = j1;
              b1 = v;
              j1 = j;
            } else {
              b2 = v;
              j2 = j;
            }
          }
        }
        r.nn1[i0 + i] = j1;
        r.nn2[i0 + i] = j2;
        r.d1[i0 + i] = std::sqrt(b1);
        r.d2[i0 + i] = j2 >= 0 ? std::sqrt(b2) : kInf;
      }
    }
  } else {
    int words = 0;
    const auto qa = pack(query, words);
    const auto ta = pack(train, words);
    const HammingFn h = hamming_fn();
    for (int i = 0; i < n; ++i) {
      const uint64_t* qi = qa.data() + static_cast<size_t>(i) * words;
      for (int j = 0; j < m; ++j)
        take(i, j, static_cast<float>(h(qi, ta.data() + static_cast<size_t>(j) * words, words)));
    }
  }
  return r;
}

SegmentKnn2 knn2_segments(const cv::Mat& query, const cv::Mat& train, const std::vector<int>& starts,
                          DistanceType type) {
  if (starts.empty() || starts.front() != 0 || starts.back() != train.rows)
    precondition_failed("knn2_segments: segment starts must run from 0 to the train rows");
  for (size_t s = 1; s < starts.size(); ++s)
    if (starts[s] < starts[s - 1]) precondition_failed("knn2_segments: segment starts must not decrease");
  SegmentKnn2 r;
  const int n = query.rows, m = train.rows, S = static_cast<int>(starts.size()) - 1;
  r.segments = S;
  const size_t cells = static_cast<size_t>(n) * S;
  r.nn1.assign(cells, -1);
  r.nn2.assign(cells, -1);
  r.d1.assign(cells, kInf);
  r.d2.assign(cells, kInf);
  if (n == 0 || m == 0) return r;
  check(query, train, type);
  if (type != DistanceType::L2) {
    // Hamming: knn2 per segment (no shared product to save).
    for (int s = 0; s < S; ++s) {
      if (starts[s + 1] == starts[s]) continue;
      const Knn2 k = knn2(query, train.rowRange(starts[s], starts[s + 1]), type);
      for (int i = 0; i < n; ++i) {
        const size_t c = static_cast<size_t>(i) * S + s;
        r.nn1[c] = k.nn1[i];
        r.nn2[c] = k.nn2[i];
        r.d1[c] = k.d1[i];
        r.d2[c] = k.d2[i];
      }
    }
    return r;
  }
  single_threaded_blas();
  const cv::Mat q = query.isContinuous() ? query : query.clone();
  const cv::Mat t = train.isContinuous() ? train : train.clone();
  const auto qn = row_norms2(q), tn = row_norms2(t);
  std::vector<float> d;
  for (int i0 = 0; i0 < n; i0 += kBlock) {
    const int b = std::min(kBlock, n - i0);
    l2_block(q, t, qn, tn, i0, b, d);
    for (int i = 0; i < b; ++i) {
      const float* row = d.data() + static_cast<size_t>(i) * m;
      for (int s = 0; s < S; ++s) {
        // The scan of knn2 over the segment's columns (same order, same ties).
        float b1 = kInf, b2 = kInf;
        int j1 = -1, j2 = -1;
        for (int j = starts[s]; j < starts[s + 1]; ++j) {
          const float v = row[j];
          if (v < b2) {
            if (v < b1) {
              b2 = b1;
              j2 = j1;
              b1 = v;
              j1 = j;
            } else {
              b2 = v;
              j2 = j;
            }
          }
        }
        const size_t c = static_cast<size_t>(i0 + i) * S + s;
        if (j1 < 0) continue;
        r.nn1[c] = j1 - starts[s];
        r.nn2[c] = j2 >= 0 ? j2 - starts[s] : -1;
        r.d1[c] = std::sqrt(b1);
        r.d2[c] = j2 >= 0 ? std::sqrt(b2) : kInf;
      }
    }
  }
  return r;
}

float descriptor_distance(const cv::Mat& a, int i, const cv::Mat& b, int j, DistanceType type) {
  if (type == DistanceType::L2) {
    const float* x = a.ptr<float>(i);
    const float* y = b.ptr<float>(j);
    double s = 0;
    for (int k = 0; k < a.cols; ++k) s += (static_cast<double>(x[k]) - y[k]) * (static_cast<double>(x[k]) - y[k]);
    return static_cast<float>(std::sqrt(s));
  }
  int s = 0;
  const uchar* x = a.ptr<uchar>(i);
  const uchar* y = b.ptr<uchar>(j);
  for (int k = 0; k < a.cols; ++k) s += __builtin_popcount(static_cast<unsigned>(x[k] ^ y[k]));
  return static_cast<float>(s);
}

void for_pairs_below(const cv::Mat& query, const cv::Mat& train, DistanceType type, float max_dist,
                     const std::function<void(int, int, float)>& f) {
  const int n = query.rows, m = train.rows;
  if (n == 0 || m == 0) return;
  check(query, train, type);
  if (type == DistanceType::L2) {
    single_threaded_blas();
    const cv::Mat q = query.isContinuous() ? query : query.clone();
    const cv::Mat t = train.isContinuous() ? train : train.clone();
    const auto qn = row_norms2(q), tn = row_norms2(t);
    const float max2 = max_dist * max_dist;
    std::vector<float> d;
    for (int i0 = 0; i0 < n; i0 += kBlock) {
      const int b = std::min(kBlock, n - i0);
      l2_block(q, t, qn, tn, i0, b, d);
      for (int i = 0; i < b; ++i)
        for (int j = 0; j < m; ++j) {
          const float v = d[static_cast<size_t>(i) * m + j];
          if (v < max2) f(i0 + i, j, std::sqrt(v));
        }
    }
  } else {
    int words = 0;
    const auto qa = pack(query, words);
    const auto ta = pack(train, words);
    const HammingFn h = hamming_fn();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) {
        const float v = static_cast<float>(
            h(qa.data() + static_cast<size_t>(i) * words, ta.data() + static_cast<size_t>(j) * words, words));
        if (v < max_dist) f(i, j, v);
      }
  }
}

}  // namespace fb
