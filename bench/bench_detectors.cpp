// Every registered 2D detector at three image sizes, on the same seeded
// procedural image, single-threaded (cv::setNumThreads(0)), so that `harris`
// and `harris.opencv` (cv::cornerHarris + the same 3x3 maxima selection) are
// compared side by side in one run, at 320 to 2048 px. Target (issue 2):
// native harris within 1.5x of the cv::cornerHarris path; issue 15: at or
// below it.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <map>

#include "harness/app/builtin.hpp"
#include "datasets/images2d.hpp"
#include "detectors/detector2d.hpp"

using namespace fb;

namespace {

const cv::Mat& image(int width) {
  static std::map<int, cv::Mat> cache;
  auto it = cache.find(width);
  if (it == cache.end()) {
    cv::Mat g;
    cv::cvtColor(synthetic_image(SyntheticKind::Shapes, {width, width * 3 / 4}, 1234), g, cv::COLOR_BGR2GRAY);
    it = cache.emplace(width, g).first;
  }
  return it->second;
}

void BM_Detect(benchmark::State& state, std::string name) {
  cv::setNumThreads(0);
  const Registry& reg = builtin_registry();
  const auto det = reg.create<Detector2D>(reg.resolve(name, "detector2d", "$"));
  const cv::Mat& img = image(static_cast<int>(state.range(0)));
  size_t n = 0;
  for (auto _ : state) {
    auto kps = det->detect(img);
    n = kps.size();
    benchmark::DoNotOptimize(kps.data());
  }
  state.counters["keypoints"] = static_cast<double>(n);
  state.counters["pixels/s"] =
      benchmark::Counter(static_cast<double>(img.total()) * state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(std::to_string(img.cols) + "x" + std::to_string(img.rows));
}

const bool registered = [] {
  for (const auto* c : builtin_registry().list("detector2d")) {
    // An external command needs its template; features.file reads features computed elsewhere.
    if (c->extra.contains("required_params") || c->origin == "file") continue;
    const std::string& name = c->name;
    benchmark::RegisterBenchmark(("BM_Detect/" + name).c_str(), BM_Detect, name)
        ->Arg(320)
        ->Arg(640)
        ->Arg(1280)
        ->Arg(2048)
        ->Unit(benchmark::kMillisecond);
  }
  return true;
}();

}  // namespace
