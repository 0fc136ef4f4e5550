#pragma once
// The JSON report: one file per run (format: reports/REPORT_FORMAT.md and
// reports/report.schema.json). Written atomically; non-finite numbers never
// appear (null plus a reason).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace fb {

using json = nlohmann::json;

constexpr int kReportSchemaVersion = 1;

// Machine, build and run context, kept apart from the results.
json provenance(std::uint64_t seed, int threads, int repetitions, const std::string& suite_hash,
                const std::string& start, const std::string& end);

// Replaces every non-finite number in `j` by null and returns how many it replaced.
size_t sanitise_non_finite(json& j);

// Writes `j` to `path` through a temporary file in the same directory, flushed
// and then renamed over `path`: readers never see a partial report, and a
// kill -9 at any point leaves `path` either as it was or complete. The
// temporary is a hidden `.<name-hash>.featbench-tmp.<pid>` (short, so any valid
// file name works); stale ones of the same `path` left by a killed run are
// removed. An existing file keeps its mode. `path` must be absent or a regular
// file (not a symbolic link, device or directory). Throws std::runtime_error
// naming the path on failure (and removes the temporary).
void write_json_atomic(const std::string& path, const json& j);
// The same for any text (tables, HTML, Markdown).
void write_text_atomic(const std::string& path, const std::string& text);
// Checks, before any work, that write_*_atomic(path) can succeed: the folder
// exists and is writable, and `path` is absent or a regular file. Throws
// std::runtime_error naming the path.
void check_output_path(const std::string& path);
// The temporary write_text_atomic(path) uses in process `pid` (for tests).
std::string atomic_temp_path(const std::string& path, long pid);

// Reads a report and checks it against reports/report.schema.json
// (reports/report_check.hpp) before any reader sees it; throws InputError
// naming the file and the JSON path for missing, malformed, wrong-version or
// wrongly typed input ("FILE: $.records[3].metrics.repeatability: expected a
// number or null, got \"x\"").
json read_report(const std::string& path);

}  // namespace fb
