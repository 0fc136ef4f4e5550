#include "harness/core/util.hpp"

#include <atomic>

#include "harness/core/timed.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include <sys/resource.h>

namespace fb {

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::uint64_t mix_seed(std::uint64_t seed, const std::string& key) {
  std::uint64_t z = seed ^ fnv1a64(key);
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string iso8601_utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

Stopwatch::Stopwatch() : wall0_(std::chrono::steady_clock::now()) { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu0_); }

double Stopwatch::wall_ms() const {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0_).count();
}

double Stopwatch::cpu_ms() const {
  std::timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return (t.tv_sec - cpu0_.tv_sec) * 1e3 + (t.tv_nsec - cpu0_.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

namespace {
std::atomic<double> g_case_budget_s{0.0};
std::atomic<double> g_series_min_time_s{0.0};
}  // namespace

void set_series_min_time(double seconds) { g_series_min_time_s = seconds; }
double series_min_time() { return g_series_min_time_s.load(); }

SetupCosts& this_thread_setup_costs() {
  thread_local SetupCosts costs;
  return costs;
}

ResourceSample this_thread_resources() {
  struct rusage u {};
  ResourceSample r;
  if (getrusage(RUSAGE_THREAD, &u) == 0) {
    r.minor_faults = u.ru_minflt;
    r.max_rss_kb = u.ru_maxrss;  // Linux: the process's peak, in KiB
  }
  return r;
}

MeterReading& MeterReading::operator+=(const MeterReading& o) {
  wall_ms += o.wall_ms;
  cpu_ms += o.cpu_ms;
  minor_faults += o.minor_faults;
  rss_growth_kb += o.rss_growth_kb;
  return *this;
}

Meter::Meter() : rss0_kb_(this_thread_resources().max_rss_kb), segment_(&used_) {}

const Meter::Reading& Meter::stop() {
  if (stopped_) return r_;
  segment_.end();
  stopped_ = true;
  r_.wall_ms = sw_.wall_ms();
  r_.cpu_ms = used_.cpu_ms();
  r_.minor_faults = static_cast<double>(used_.minor_faults.load());
  r_.rss_growth_kb = static_cast<double>(this_thread_resources().max_rss_kb - rss0_kb_);
  return r_;
}

void Samples::add(const Meter::Reading& r) {
  wall.push_back(r.wall_ms);
  cpu.push_back(r.cpu_ms);
  resources.minor_faults.push_back(r.minor_faults);
  resources.rss_growth_kb.push_back(r.rss_growth_kb);
}

void set_case_budget(double seconds) { g_case_budget_s = seconds; }
double case_budget() { return g_case_budget_s.load(); }

void check_case_budget(double elapsed_s, int done, int reps) {
  const double b = case_budget();
  if (b <= 0 || elapsed_s <= b) return;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "over the case time budget: %d of %d timed calls took %.1f s (budget %g s: --case-timeout or the "
                "suite's case_timeout_s)",
                done, reps, elapsed_s, b);
  throw CaseTimeout(buf);
}

}  // namespace fb
