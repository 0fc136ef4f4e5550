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

// Squared L2 distances of every query row to every train row, block by block:
// f(i0, n, d) with d the n x train.rows distances of query rows [i0, i0 + n).
template <class F>
void for_l2_blocks(const cv::Mat& query, const cv::Mat& train, F&& f) {
  single_threaded_blas();
  const cv::Mat q = query.isContinuous() ? query : query.clone();
  const cv::Mat t = train.isContinuous() ? train : train.clone();
  const auto qn = row_norms2(q), tn = row_norms2(t);
  std::vector<float> d;
  for (int i0 = 0; i0 < q.rows; i0 += kBlock) {
    const int b = std::min(kBlock, q.rows - i0);
    l2_block(q, t, qn, tn, i0, b, d);
    f(i0, b, static_cast<const std::vector<float>&>(d));
  }
}

// The two smallest values of row[from, to) and their columns (-1: none); of equal values the first is kept.
struct TwoSmallest {
  float v1 = kInf, v2 = kInf;
  int j1 = -1, j2 = -1;
};
TwoSmallest two_smallest(const float* row, int from, int to) {
  TwoSmallest r;
  for (int j = from; j < to; ++j) {
    const float v = row[j];
    if (v < r.v2) {
      if (v < r.v1) {
        r.v2 = r.v1;
        r.j2 = r.j1;
        r.v1 = v;
        r.j1 = j;
      } else {
        r.v2 = v;
        r.j2 = j;
      }
    }
  }
  return r;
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
    for_l2_blocks(query, train, [&](int i0, int b, const std::vector<float>& d) {
      for (int i = 0; i < b; ++i) {
        const TwoSmallest t = two_smallest(d.data() + static_cast<size_t>(i) * m, 0, m);
        r.nn1[i0 + i] = t.j1;
        r.nn2[i0 + i] = t.j2;
        r.d1[i0 + i] = std::sqrt(t.v1);
        r.d2[i0 + i] = t.j2 >= 0 ? std::sqrt(t.v2) : kInf;
      }
    });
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
  for_l2_blocks(query, train, [&](int i0, int b, const std::vector<float>& d) {
    for (int i = 0; i < b; ++i)
      for (int s = 0; s < S; ++s) {
        // knn2's scan over the segment's columns (same order, same ties).
        const TwoSmallest t = two_smallest(d.data() + static_cast<size_t>(i) * m, starts[s], starts[s + 1]);
        if (t.j1 < 0) continue;
        const size_t c = static_cast<size_t>(i0 + i) * S + s;
        r.nn1[c] = t.j1 - starts[s];
        r.nn2[c] = t.j2 >= 0 ? t.j2 - starts[s] : -1;
        r.d1[c] = std::sqrt(t.v1);
        r.d2[c] = t.j2 >= 0 ? std::sqrt(t.v2) : kInf;
      }
  });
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
    const float max2 = max_dist * max_dist;
    for_l2_blocks(query, train, [&](int i0, int b, const std::vector<float>& d) {
      for (int i = 0; i < b; ++i)
        for (int j = 0; j < m; ++j) {
          const float v = d[static_cast<size_t>(i) * m + j];
          if (v < max2) f(i0 + i, j, std::sqrt(v));
        }
    });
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
