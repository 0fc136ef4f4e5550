// Every registered 2D descriptor at 1k and 5k keypoints, and brute-force
// matching of 5k x 5k descriptors (128 floats, as SIFT; 32 bytes, as ORB).
// Target (issue 3): 5k x 5k 128-d float matching under 100 ms on one core.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include <random>

#include "harness/app/builtin.hpp"
#include "datasets/images2d.hpp"
#include "descriptors/descriptor2d.hpp"
#include "descriptors/matching.hpp"

using namespace fb;

namespace {

const cv::Mat& image() {
  static const cv::Mat g = [] {
    cv::Mat gray;
    cv::cvtColor(synthetic_image(SyntheticKind::Shapes, {1280, 960}, 77), gray, cv::COLOR_BGR2GRAY);
    return gray;
  }();
  return g;
}

// Keypoints at random positions, SIFT-like sizes (4..32 px) and orientations.
std::vector<cv::KeyPoint> keypoints(int n) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> ux(80, 1200), uy(80, 880), ul(std::log(4.f), std::log(32.f)), ua(0, 360);
  std::vector<cv::KeyPoint> k;
  for (int i = 0; i < n; ++i) k.emplace_back(cv::Point2f(ux(rng), uy(rng)), std::exp(ul(rng)), ua(rng));
  return k;
}

void BM_Describe(benchmark::State& state, std::string name) {
  cv::setNumThreads(0);
  const Registry& reg = builtin_registry();
  const auto d = reg.create<Descriptor2D>(reg.resolve(name, "descriptor2d", "$"));
  const auto kps = keypoints(static_cast<int>(state.range(0)));
  size_t n = 0;
  for (auto _ : state) {
    Described out = d->compute(image(), kps);
    n = out.keypoints.size();
    benchmark::DoNotOptimize(out.descriptors.data);
  }
  state.counters["described"] = static_cast<double>(n);
  state.counters["keypoints/s"] =
      benchmark::Counter(static_cast<double>(kps.size()) * state.iterations(), benchmark::Counter::kIsRate);
}

const bool registered = [] {
  for (const auto* c : builtin_registry().list("descriptor2d")) {
    // An external command needs its template; features.file reads features computed elsewhere.
    if (c->extra.contains("required_params") || c->origin == "file") continue;
    const std::string& name = c->name;
    benchmark::RegisterBenchmark(("BM_Describe/" + name).c_str(), BM_Describe, name)
        ->Arg(1000)
        ->Arg(5000)
        ->Unit(benchmark::kMillisecond);
  }
  return true;
}();

void BM_Match_L2_128(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  cv::Mat a(n, 128, CV_32F), b(n, 128, CV_32F);
  cv::RNG rng(1);
  rng.fill(a, cv::RNG::UNIFORM, 0, 100);
  rng.fill(b, cv::RNG::UNIFORM, 0, 100);
  for (auto _ : state) {
    Knn2 k = knn2(a, b, DistanceType::L2);
    benchmark::DoNotOptimize(k.nn1.data());
  }
  state.counters["pairs/s"] =
      benchmark::Counter(static_cast<double>(n) * n * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Match_L2_128)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);

void BM_Match_Hamming_256(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  cv::Mat a(n, 32, CV_8U), b(n, 32, CV_8U);
  cv::RNG rng(2);
  rng.fill(a, cv::RNG::UNIFORM, 0, 256);
  rng.fill(b, cv::RNG::UNIFORM, 0, 256);
  for (auto _ : state) {
    Knn2 k = knn2(a, b, DistanceType::Hamming);
    benchmark::DoNotOptimize(k.nn1.data());
  }
  state.counters["pairs/s"] =
      benchmark::Counter(static_cast<double>(n) * n * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Match_Hamming_256)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);

}  // namespace
