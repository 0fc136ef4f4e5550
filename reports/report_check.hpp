#pragma once
// Checks of untrusted input documents before any reader touches them: a
// featbench report against reports/report.schema.json (embedded at build time,
// validated with valijson), a Google Benchmark JSON file against the fields
// compare reads. Every failure is one InputError line naming the file, the
// JSON path and the offending value:
//   FILE: $.records[3].metrics.repeatability: expected a number or null, got "x"
#include <string>

#include <nlohmann/json.hpp>

namespace fb {

using json = nlohmann::json;

// Deepest nesting accepted in a report or Google Benchmark file: real reports
// nest about 8 levels; the limit keeps recursive readers (dump, the HTML
// provenance table) far from the stack's end.
constexpr int kMaxJsonDepth = 64;

// The text of reports/report.schema.json, as built into the binary.
const char* report_schema_text();

// Throws InputError(file, "$.path: ...") when `report` does not satisfy the
// report schema (or nests deeper than kMaxJsonDepth).
void validate_report(const json& report, const std::string& file);

// Throws InputError(file, "$.path: ...") when a Google Benchmark JSON file
// lacks or mistypes a field that compare reads.
void validate_gbench(const json& doc, const std::string& file);

// Parses `path` as JSON: throws InputError naming the file for an unreadable
// or malformed file (one line, without nlohmann's exception prefix).
json parse_json_file(const std::string& path, const std::string& what = "file");

// "$.a" + key -> "$.a.key", or "$.a[\"odd key\"]" when the key is not a plain
// identifier (JSON-quoted: a newline in a key cannot break the message's line).
std::string json_path_member(const std::string& base, const std::string& key);
std::string json_path_index(const std::string& base, size_t i);

// A short one-line rendering of a value for messages: strings and numbers
// JSON-quoted (cut after about 60 characters), "an object" / "an array".
std::string describe_value(const json& v);

// The member `key` of `j`, or a null when `j` is not an object or has no such
// member. Never inserts (const operator[] on an absent key is undefined).
const json& member(const json& j, const std::string& key);
// The member `key` of `j` when it is a string, else `fallback`.
std::string string_member(const json& j, const std::string& key, const std::string& fallback = "");

}  // namespace fb
