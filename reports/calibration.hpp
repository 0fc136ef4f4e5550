#pragma once
// A short, fixed CPU workload timed when a report is written, so that
// `featbench compare --normalize` can compare times taken on machines of
// different speed (README: "Timings across machines").
//
// What it measures: single-thread scalar speed of a dependent floating-point
// and integer chain (a logistic-map recurrence perturbed by xorshift64), a few
// tens of milliseconds, median of `runs`. What it cannot capture: cache and
// memory bandwidth, SIMD width (AVX2 vs AVX-512 code paths in OpenCV), turbo
// and thermal state during the run itself, noisy neighbours, thread scaling.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fb {

// Workload identifier: bump it if the workload changes (times of different
// workloads are not comparable; compare refuses to normalise across them).
constexpr const char* kCalibrationWorkload = "fb-calib-1: 2^23-step logistic/xorshift chain, scalar";

// One run of the workload; returns its checksum (keeps the optimiser honest).
double calibration_workload_once();

// Times `runs` runs (wall, ms) and returns {"workload", "median_ms", "samples_ms", "checksum"}.
nlohmann::json calibrate(int runs = 5);

}  // namespace fb
