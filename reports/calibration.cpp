// Calibration workload (see calibration.hpp). A latency-bound dependent chain:
// the compiler cannot vectorise or reorder it, so its time tracks the core's
// scalar floating-point/integer speed and clock, nothing else.
#include "reports/calibration.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>

namespace fb {

double calibration_workload_once() {
  std::uint64_t s = 0x9E3779B97F4A7C15ull;  // fixed seed
  double x = 0.123456789, acc = 0.0;
  for (std::uint32_t i = 0; i < (1u << 23); ++i) {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    const double r = 3.7 + 0.29 * static_cast<double>(s >> 40) * (1.0 / 16777216.0);
    x = r * x * (1.0 - x);
    acc += x;
  }
  return acc;
}

nlohmann::json calibrate(int runs) {
  std::vector<double> ms;
  double checksum = 0;
  for (int k = 0; k < std::max(1, runs); ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    checksum = calibration_workload_once();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  const double med = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  return {{"workload", kCalibrationWorkload}, {"median_ms", med}, {"samples_ms", ms}, {"checksum", checksum}};
}

}  // namespace fb
