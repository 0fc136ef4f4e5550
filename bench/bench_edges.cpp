// Every registered edge detector (kind edge2d) at three sizes on the same
// seeded synthetic colour image, single-threaded (cv::setNumThreads(0)).
// Target (issue 4): cumani at sigma 1 on a 2048^2 colour image under 10x the
// time of canny.opencv on the same input (which includes its BGR2GRAY).
// Issue 15: the bare OpenCV calls beside them (BM_EdgesBare: cvtColor +
// GaussianBlur(sigma 1) + cv::Canny, the work canny.opencv wraps): cumani
// within 4x of it at 512-2048 px, canny.opencv within 1.2x of it.
// BM_Edges/<name> asks for everything a detector returns (map, points and the
// gradient plane of every pixel, which the 2-D reconstruction reads);
// BM_EdgesNoGradient/<name> for the map and the points only (EdgeRequest::
// gradient false: what the edges task asks for without reconstruction, and
// the like-for-like peer of a bare cv::Canny, which returns no gradient).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <map>

#include "harness/app/builtin.hpp"
#include "datasets/edges2d.hpp"
#include "detectors/edge2d.hpp"

using namespace fb;

namespace {

const cv::Mat& image(int side) {
  static std::map<int, cv::Mat> cache;
  auto it = cache.find(side);
  if (it == cache.end()) {
    EdgeSynthOptions o;
    o.size = {side, side};
    o.cell = std::max(64, side / 8);
    it = cache.emplace(side, synthetic_edge_image(o, 1234).image).first;
  }
  return it->second;
}

void BM_Edges(benchmark::State& state, std::string name, bool gradient) {
  cv::setNumThreads(0);
  const Registry& reg = builtin_registry();
  const auto det = reg.create<Edge2D>(reg.resolve(name, "edge2d", "$"));
  const cv::Mat& img = image(static_cast<int>(state.range(0)));
  EdgeRequest want;
  want.gradient = gradient;
  size_t n = 0;
  for (auto _ : state) {
    EdgeMap e = det->detect(img, want);
    n = e.points.size();
    benchmark::DoNotOptimize(e.map.data);
  }
  state.counters["edge_px"] = static_cast<double>(n);
  state.SetLabel(std::to_string(img.cols) + "x" + std::to_string(img.rows));
}

// The bare peer: what canny.opencv computes its edges with (defaults: sigma
// 1, thresholds 4 and 8 gray levels per px, 3x3 Sobel, L2 norm).
void BM_EdgesBare(benchmark::State& state) {
  cv::setNumThreads(0);
  const cv::Mat& img = image(static_cast<int>(state.range(0)));
  cv::Mat g, e;
  for (auto _ : state) {
    cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
    cv::GaussianBlur(g, g, cv::Size(0, 0), 1.0, 1.0, cv::BORDER_REFLECT_101);
    cv::Canny(g, e, 8 * 4.0, 8 * 8.0, 3, true);
    benchmark::DoNotOptimize(e.data);
  }
  state.SetLabel(std::to_string(img.cols) + "x" + std::to_string(img.rows));
}
BENCHMARK(BM_EdgesBare)->Arg(256)->Arg(512)->Arg(2048)->Unit(benchmark::kMillisecond);

const bool registered = [] {
  for (const auto& name : builtin_registry().names("edge2d"))
    for (const bool gradient : {true, false})
      benchmark::RegisterBenchmark(((gradient ? "BM_Edges/" : "BM_EdgesNoGradient/") + name).c_str(), BM_Edges, name,
                                   gradient)
          ->Arg(256)
          ->Arg(512)
          ->Arg(2048)
          ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
