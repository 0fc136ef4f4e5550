// BM_Calibration: the report's calibration workload (reports/calibration.hpp)
// as a microbenchmark, so `featbench compare --normalize` can scale Google
// Benchmark files by machine speed exactly as it scales featbench reports.
#include <benchmark/benchmark.h>

#include "reports/calibration.hpp"

static void BM_Calibration(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(fb::calibration_workload_once());
  state.SetLabel(fb::kCalibrationWorkload);
}
BENCHMARK(BM_Calibration)->Unit(benchmark::kMillisecond)->Iterations(1);
