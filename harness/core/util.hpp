#pragma once
// Small shared helpers: hashing for seeds and suite ids, clocks, time stamps.
#include <chrono>
#include <cstdint>
#include <ctime>
#include <string>
#include <vector>

namespace fb {

std::uint64_t fnv1a64(const std::string& s);
// splitmix64 finaliser: decorrelates seeds derived from (suite seed, case key).
std::uint64_t mix_seed(std::uint64_t seed, const std::string& key);
std::string hex64(std::uint64_t v);
std::string iso8601_utc_now();

// Wall and per-thread CPU time of one call, in milliseconds.
class Stopwatch {
 public:
  Stopwatch();
  double wall_ms() const;
  double cpu_ms() const;

 private:
  std::chrono::steady_clock::time_point wall0_;
  std::timespec cpu0_{};
};

double median(std::vector<double> v);

// Comma-separated list with surrounding blanks trimmed and empty items dropped
// (parameters such as "leuvenA.jpg, graf1.png").
std::vector<std::string> split_list(const std::string& s);

}  // namespace fb
