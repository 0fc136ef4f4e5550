// Repeatability of 1k / 5k / 20k keypoints per image: featbench's evaluation
// (spatial index, the overlap bound, exact overlap) beside
// cv::evaluateFeatureDetector on the same input, and featbench without the
// overlap bound (RepeatabilityOptions::overlap_bound = false, the same results).
// Targets (issue 2): under 50 ms at 5k, and at least 20x faster than OpenCV's;
// issue 15: at least 100x faster than OpenCV's at 5k and 20k.
// The keypoints are SIFT-like (sizes 3..40 px, log-uniform) spread over an
// 800 x 640 image pair related by the Graffiti homography, 70% of them
// repeated with 1 px jitter, the rest clutter.
#include <benchmark/benchmark.h>

#include <opencv2/features2d.hpp>

#include <cmath>
#include <map>
#include <random>

#include "harness/geometry/geometry2d.hpp"
#include "harness/metrics/repeatability2d.hpp"

using namespace fb;

namespace {

struct Input {
  std::vector<cv::KeyPoint> a, b;
  cv::Matx33d H;
  cv::Size size{800, 640};
};

Input make_input(int n) {
  Input in;
  in.H = cv::Matx33d(7.6285898e-01, -2.9922929e-01, 2.2567123e+02, 3.3443473e-01, 1.0143901e+00, -7.6999973e+01,
                     3.4663091e-04, -1.4364524e-05, 1.0);
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> ux(0, 800), uy(0, 640), ulog(std::log(3.f), std::log(40.f)), jit(-1, 1),
      u01(0, 1);
  for (int i = 0; i < n; ++i) in.a.emplace_back(cv::Point2f(ux(rng), uy(rng)), std::exp(ulog(rng)));
  for (int i = 0; i < n; ++i) {
    if (u01(rng) < 0.7f) {
      const auto& k = in.a[i];
      const cv::Point2d p = apply_homography(in.H, {k.pt.x, k.pt.y});
      const double s = std::sqrt(std::fabs(cv::determinant(homography_jacobian(in.H, {k.pt.x, k.pt.y}))));
      in.b.emplace_back(cv::Point2f(static_cast<float>(p.x) + jit(rng), static_cast<float>(p.y) + jit(rng)),
                        static_cast<float>(k.size * s));
    } else {
      in.b.emplace_back(cv::Point2f(ux(rng), uy(rng)), std::exp(ulog(rng)));
    }
  }
  return in;
}

const Input& input(int n) {
  static std::map<int, Input> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, make_input(n)).first;
  return it->second;
}

void run_featbench(benchmark::State& state, bool bound) {
  const Input& in = input(static_cast<int>(state.range(0)));
  RepeatabilityOptions opt;
  opt.overlap_bound = bound;
  RepeatabilityResult r;
  for (auto _ : state) {
    r = evaluate_repeatability(in.a, in.b, in.H, in.size, in.size, opt);
    benchmark::DoNotOptimize(r.correspondences);
  }
  state.counters["correspondences"] = r.correspondences;
  state.counters["candidate_pairs"] = static_cast<double>(r.candidate_pairs);
  state.counters["bounded_pairs"] = static_cast<double>(r.bounded_pairs);
  state.counters["repeatability"] = r.repeatability;
}
void BM_Repeatability_featbench(benchmark::State& state) { run_featbench(state, true); }
void BM_Repeatability_featbench_unbounded(benchmark::State& state) { run_featbench(state, false); }
BENCHMARK(BM_Repeatability_featbench)->Arg(1000)->Arg(5000)->Arg(20000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Repeatability_featbench_unbounded)->Arg(1000)->Arg(5000)->Arg(20000)->Unit(benchmark::kMillisecond);

void BM_Repeatability_opencv(benchmark::State& state) {
  const Input& in = input(static_cast<int>(state.range(0)));
  const cv::Mat img(in.size, CV_8U, cv::Scalar(0));
  float rep = 0;
  int corr = 0;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> a = in.a, b = in.b;
    cv::evaluateFeatureDetector(img, img, cv::Mat(in.H), &a, &b, rep, corr, cv::Ptr<cv::FeatureDetector>());
    benchmark::DoNotOptimize(corr);
  }
  state.counters["correspondences"] = corr;
  state.counters["repeatability"] = rep;
}
// OpenCV samples every overlap on a grid: seconds per iteration at 5k (tens of
// seconds at 20k), so one iteration is measured (use --benchmark_repetitions
// for a spread).
BENCHMARK(BM_Repeatability_opencv)->Arg(1000)->Arg(5000)->Arg(20000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
