// The read-only-input check (harness/tasks/input_guard.hpp) runs around every
// component call: its cost per image, beside what it guards (README: Guarantees).
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "harness/tasks/input_guard.hpp"

namespace {

void BM_ContentHash(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), ch = static_cast<int>(state.range(1));
  cv::Mat img(w * 3 / 4, w, CV_8UC(ch));
  cv::randu(img, 0, 255);
  for (auto _ : state) benchmark::DoNotOptimize(fb::content_hash(img));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(img.total() * img.elemSize()));
}
BENCHMARK(BM_ContentHash)->ArgNames({"width", "channels"})->Args({640, 1})->Args({640, 3})->Args({2048, 3});

}  // namespace
