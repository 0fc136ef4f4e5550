// The helpers every task shares (declared in harness/tasks/task.hpp): progress
// on stderr, the record skeleton, metrics with null reasons, timing entries.
#include "harness/tasks/task.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "harness/core/command.hpp"
#include "harness/core/timed.hpp"
#include "harness/core/util.hpp"
#include "harness/tasks/overlay_case.hpp"

namespace fb {


namespace {
double steady_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string seconds_text(double s) {
  char b[32];
  if (s < 90) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 5400) std::snprintf(b, sizeof b, "%.1f min", s / 60);
  else std::snprintf(b, sizeof b, "%.1f h", s / 3600);
  return b;
}
}  // namespace

void Progress::plan(size_t tasks, long cases) {
  std::lock_guard<std::mutex> lock(mu_);
  tasks_ = tasks;
  cases_total_ = cases;
  cases_done_ = 0;
  task_ = 0;
  start_ = steady_now();
}

void Progress::tick(long n) {
  done_ += n;
  Progress& top = parent_ ? *parent_ : *this;
  if (!top.enabled_) return;
  std::lock_guard<std::mutex> lock(top.mu_);
  top.print_locked(steady_now(), false);
}

Progress::~Progress() {
  if (!parent_) return;
  std::lock_guard<std::mutex> lock(parent_->mu_);
  auto& r = parent_->running_;
  r.erase(std::remove(r.begin(), r.end(), this), r.end());
}

std::unique_ptr<Progress> Progress::task(const std::string& label, long cases) {
  auto child = std::make_unique<Progress>(false);
  child->parent_ = this;
  child->label_ = label;
  child->task_cases_ = cases;
  std::lock_guard<std::mutex> lock(mu_);
  label_ = label;
  ++task_;
  running_.push_back(child.get());
  return child;
}

double Progress::running_share_locked() const {
  auto share = [](const Progress& p) {
    const long done = p.done_.load(), total = std::max(p.total_.load(), done);
    return total > 0 ? static_cast<double>(p.task_cases_) * done / total : 0.0;
  };
  double part = share(*this);
  for (const Progress* c : running_) part += share(*c);
  return part;
}

void Progress::print_locked(double now, bool force) {
  if (start_ < 0) start_ = now;
  // Stay quiet for short runs; then redraw twice a second on a terminal and
  // print a line every 10 s into a log.
  const bool tty = ::isatty(2);
  if (!force && (now - start_ < 2.0 || now - last_print_ < (tty ? 0.5 : 10.0))) return;
  if (force && now - start_ < 2.0) return;
  last_print_ = now;
  const double cases_done = static_cast<double>(cases_done_) + running_share_locked();
  const double elapsed = now - start_;
  std::string eta = "ETA -";
  if (cases_done >= 1) eta = "ETA " + seconds_text(elapsed / cases_done * std::max(0.0, cases_total_ - cases_done));
  std::fprintf(stderr, "%s[featbench] task %zu/%zu %s: %.0f/%ld cases (%3.0f%%), %s elapsed, %s%s", tty ? "\r" : "",
               task_, std::max(tasks_, task_), label_.c_str(), cases_done, cases_total_,
               100.0 * cases_done / std::max(1L, cases_total_), seconds_text(elapsed).c_str(), eta.c_str(),
               tty ? "\033[K" : "\n");
  std::fflush(stderr);
  printed_ = tty;
}

void Progress::begin(const std::string& label, long cases) {
  std::lock_guard<std::mutex> lock(mu_);
  label_ = label;
  ++task_;
  total_ = 0;
  done_ = 0;
  task_cases_ = cases;
}

void Progress::task_done(long cases, long kept) {
  // A child's end is counted in the run's line, which stops counting its steps.
  Progress& top = parent_ ? *parent_ : *this;
  std::lock_guard<std::mutex> lock(top.mu_);
  top.cases_total_ -= cases - kept;
  top.cases_done_ += kept;
  total_ = 0;
  done_ = 0;
  task_cases_ = 0;
  if (parent_) top.running_.erase(std::remove(top.running_.begin(), top.running_.end(), this), top.running_.end());
  if (top.enabled_) top.print_locked(steady_now(), true);
}

void Progress::finish() {
  if (printed_) std::fprintf(stderr, "\n");
  printed_ = false;
}

void keep_selected(const RunSettings& s, std::vector<json>& records, Progress& progress) {
  const long cases = static_cast<long>(records.size());
  std::vector<json> kept;
  kept.reserve(records.size());
  for (size_t k = 0; k < records.size(); ++k) {
    json& r = records[k];
    if (r.is_null() || !s.runs(k, r)) continue;
    if (s.select) r["case_index"] = k;
    kept.push_back(std::move(r));
  }
  records = std::move(kept);
  progress.task_done(cases, static_cast<long>(records.size()));
}

std::string CaseId::str() const {
  std::string s = label;
  for (const std::string* part : {&components, &item, &pair})
    if (!part->empty()) s += "/" + *part;
  return s;
}

json new_record(const std::string& task, const CaseId& id) {
  const std::string case_id = id.str();
  const std::string& label = id.label;
  return json{{"case_id", case_id},
              {"task", task},
              {"label", label},
              {"status", "ok"},
              {"error", nullptr},
              {"metrics", json::object()},
              {"null_reasons", json::object()},
              {"timing", json::object()}};
}

void set_metric(json& record, const std::string& name, double v, const std::string& reason) {
  if (std::isfinite(v)) {
    record["metrics"][name] = v;
  } else {
    record["metrics"][name] = nullptr;
    record["null_reasons"][name] = reason.empty() ? std::string("not finite") : reason;
  }
}

json timing_json(const std::vector<double>& wall, const std::vector<double>& cpu, const ChildTiming* child) {
  auto stats = [](const std::vector<double>& v) {
    if (v.empty()) return json(nullptr);
    return json{{"median", median(v)},
                {"min", *std::min_element(v.begin(), v.end())},
                {"max", *std::max_element(v.begin(), v.end())},
                {"samples", v}};
  };
  json t{{"repetitions", wall.size()}, {"wall_ms", stats(wall)}, {"cpu_ms", stats(cpu)}};
  if (child && !child->minor_faults.empty()) {
    t["minor_faults"] = stats(child->minor_faults);
    t["rss_growth_kb"] = stats(child->rss_growth_kb);
  }
  if (child && child->setup.count > 0)
    t["setup"] = {{"objects", child->setup.count}, {"wall_ms", child->setup.wall_ms}, {"cpu_ms", child->setup.cpu_ms}};
  if (child && child->any()) {
    t["child_cpu_ms"] = stats(child->cpu_ms);
    t["child_wall_ms"] = stats(child->wall_ms);
    t["processes_per_call"] = wall.empty() ? 0.0 : static_cast<double>(child->processes) / wall.size();
    t["process_start"] = process_start_json(child->start);
  }
  return t;
}

json timing_json(const Samples& s) { return timing_json(s.wall, s.cpu, &s.resources); }
json timing_json(const Meter::Reading& r) { return timing_json(Samples(r)); }

void fail_record(json& record, const std::string& message) {
  record["status"] = "failed";
  record["error"] = message;
  record["metrics"] = json::object();
  record["timing"] = json::object();
}

std::string component_label(const ComponentRef& ref) {
  std::string out = ref.name;
  std::string extra;
  for (auto it = ref.params.values().begin(); it != ref.params.values().end(); ++it) {
    if (!ref.params.given(it.key())) continue;
    extra += (extra.empty() ? "" : ",") + it.key() + "=" + (it->is_string() ? it->get<std::string>() : it->dump());
  }
  return extra.empty() ? out : out + "[" + extra + "]";
}

double OverlayCase::error_px(size_t k) const {
  const cv::Point2f a = kps_a[pairs[k].first].pt, b = kps_b[pairs[k].second].pt;
  const cv::Vec3d h = H * cv::Vec3d(a.x, a.y, 1.0);
  return std::hypot(h[0] / h[2] - b.x, h[1] / h[2] - b.y);
}

}  // namespace fb
