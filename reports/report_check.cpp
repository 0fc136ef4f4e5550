// Input checks (see report_check.hpp). The report schema is checked with
// valijson (Debian's libvalijson-dev, header-only; draft 7 keywords, which the
// schema restricts itself to: tests/test_untrusted_reports.cpp checks that);
// the message is then worded from the schema node at the failing path.
#include "reports/report_check.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <regex>
#include <stdexcept>
#include <vector>

#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#include "harness/core/errors.hpp"
#include "reports/report.hpp"

namespace fb {
namespace {

const json kNull;

bool plain_identifier(const std::string& k) {
  if (k.empty() || !(std::isalpha(static_cast<unsigned char>(k[0])) || k[0] == '_')) return false;
  return std::all_of(k.begin(), k.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

// Cuts `s` to at most `n` bytes without splitting a UTF-8 sequence.
std::string cut_utf8(const std::string& s, size_t n) {
  if (s.size() <= n) return s;
  size_t e = n;
  while (e > 0 && (static_cast<unsigned char>(s[e]) & 0xC0) == 0x80) --e;
  return s.substr(0, e) + "…";
}

// Throws when `j` nests deeper than kMaxJsonDepth (iterative: no recursion on
// the input's shape).
void check_depth(const json& j, const std::string& file) {
  std::vector<std::pair<const json*, int>> todo{{&j, 1}};
  while (!todo.empty()) {
    const auto [v, d] = todo.back();
    todo.pop_back();
    if (!v->is_structured()) continue;
    if (d > kMaxJsonDepth)
      throw InputError(file, "nests deeper than " + std::to_string(kMaxJsonDepth) + " levels (not a featbench report)");
    for (const auto& c : *v) todo.emplace_back(&c, d + 1);
  }
}

const json& schema_doc() {
  static const json doc = json::parse(report_schema_text());
  return doc;
}

const valijson::Schema& report_schema() {
  // Schema is neither copyable nor movable: built in place, once (thread-safe static).
  static const std::unique_ptr<valijson::Schema> schema = [] {
    auto s = std::make_unique<valijson::Schema>();
    valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
    valijson::adapters::NlohmannJsonAdapter adapter(schema_doc());
    parser.populateSchema(adapter, *s);
    return s;
  }();
  return *schema;
}

// Follows local "$ref"s ("#/$defs/record").
const json* resolve(const json* node) {
  for (int i = 0; node && i < 16 && node->is_object() && node->contains("$ref"); ++i) {
    const json& ref = (*node)["$ref"];
    if (!ref.is_string() || ref.get<std::string>().rfind("#", 0) != 0) return nullptr;
    const json::json_pointer p(ref.get<std::string>().substr(1));
    node = schema_doc().contains(p) ? &schema_doc()[p] : nullptr;
  }
  return node;
}

std::string type_phrase(const std::string& t) {
  if (t == "integer") return "an integer";
  if (t == "number") return "a number";
  if (t == "string") return "a string";
  if (t == "object") return "an object";
  if (t == "array") return "an array";
  if (t == "boolean") return "true or false";
  return t;  // null
}

bool has_type(const json& v, const std::string& t) {
  if (t == "integer") return v.is_number_integer();
  if (t == "number") return v.is_number();
  if (t == "string") return v.is_string();
  if (t == "object") return v.is_object();
  if (t == "array") return v.is_array();
  if (t == "boolean") return v.is_boolean();
  if (t == "null") return v.is_null();
  return false;
}

// What schema node `s` says is wrong with `v`, or "" when `s` accepts `v`
// as far as these keywords go.
std::string violation(const json& s, const json& v) {
  if (s.contains("type")) {
    std::vector<std::string> types;
    if (s["type"].is_string()) types.push_back(s["type"]);
    else
      for (const auto& t : s["type"]) types.push_back(t);
    if (std::none_of(types.begin(), types.end(), [&](const std::string& t) { return has_type(v, t); })) {
      std::string want;
      for (size_t i = 0; i < types.size(); ++i)
        want += (i ? (i + 1 == types.size() ? " or " : ", ") : "") + type_phrase(types[i]);
      return "expected " + want + ", got " + describe_value(v);
    }
  }
  if (s.contains("const") && v != s["const"]) return "expected " + s["const"].dump() + ", got " + describe_value(v);
  if (s.contains("enum") && std::find(s["enum"].begin(), s["enum"].end(), v) == s["enum"].end()) {
    std::string want;
    for (const auto& e : s["enum"]) want += (want.empty() ? "" : ", ") + e.dump();
    return "expected one of " + want + ", got " + describe_value(v);
  }
  if (s.contains("required") && v.is_object())
    for (const auto& k : s["required"])
      if (!v.contains(k.get<std::string>())) return "missing required key " + k.dump();
  if (s.contains("pattern") && v.is_string() &&
      !std::regex_search(v.get<std::string>(), std::regex(s["pattern"].get<std::string>())))
    return "expected a string matching " + s["pattern"].dump() + ", got " + describe_value(v);
  if (s.contains("minimum") && v.is_number() && v.get<double>() < s["minimum"].get<double>())
    return "expected at least " + s["minimum"].dump() + ", got " + describe_value(v);
  return "";
}

// The one-line message for valijson's first (deepest) error.
std::string wording(const json& doc, const valijson::ValidationResults::Error& e) {
  std::string path = "$";
  const json* v = &doc;
  const json* s = resolve(&schema_doc());
  for (size_t i = 1; i < e.context.size(); ++i) {  // context[0] is "<root>"
    const std::string& seg = e.context[i];
    if (seg.size() < 2 || seg.front() != '[' || seg.back() != ']') break;
    const std::string key = seg.substr(1, seg.size() - 2);
    if (v && v->is_array()) {
      size_t idx = 0;
      try {
        idx = std::stoul(key);
      } catch (const std::exception&) {
        break;
      }
      path = json_path_index(path, idx);
      v = idx < v->size() ? &(*v)[idx] : nullptr;
      s = s && s->contains("items") && (*s)["items"].is_object() ? resolve(&(*s)["items"]) : nullptr;
    } else {
      path = json_path_member(path, key);
      v = v && v->is_object() && v->contains(key) ? &(*v)[key] : nullptr;
      if (s && s->contains("properties") && (*s)["properties"].contains(key)) s = resolve(&(*s)["properties"][key]);
      else if (s && s->contains("additionalProperties") && (*s)["additionalProperties"].is_object())
        s = resolve(&(*s)["additionalProperties"]);
      else s = nullptr;
    }
  }
  std::string what;
  if (s && v) what = violation(*s, *v);
  if (what.empty()) {
    // valijson's own words ("Failed to match regex ...").
    what = e.description;
    if (!what.empty() && what.back() == '.') what.pop_back();
    if (!what.empty()) what[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(what[0])));
    what = cut_utf8(json(what).dump(), 200);
    what = "does not satisfy the report schema: " + what.substr(1, what.size() - 2);
  }
  return path + ": " + what;
}

}  // namespace

std::string json_path_member(const std::string& base, const std::string& key) {
  if (plain_identifier(key)) return base + "." + key;
  return base + "[" + cut_utf8(json(key).dump(), 120) + "]";
}

std::string json_path_index(const std::string& base, size_t i) { return base + "[" + std::to_string(i) + "]"; }

std::string describe_value(const json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  return cut_utf8(v.dump(-1, ' ', false, json::error_handler_t::replace), 60);
}

const json& member(const json& j, const std::string& key) {
  if (!j.is_object()) return kNull;
  const auto it = j.find(key);
  return it == j.end() ? kNull : *it;
}

std::string string_member(const json& j, const std::string& key, const std::string& fallback) {
  const json& v = member(j, key);
  return v.is_string() ? v.get<std::string>() : fallback;
}

json parse_json_file(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw InputError(path, "is a folder, not a " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read " + what);
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    // parse_error, or out_of_range for a number past double's range ("1e999"):
    // nlohmann's text without its "[json.exception.parse_error.101] parse error" prefix.
    std::string m = e.what();
    if (const auto b = m.find("] "); m.rfind("[json.exception.", 0) == 0 && b != std::string::npos) m = m.substr(b + 2);
    if (m.rfind("parse error ", 0) == 0) m = m.substr(12);
    throw InputError(path, (m.rfind("at ", 0) == 0 ? "malformed JSON " : "malformed JSON: ") + cut_utf8(m, 300));
  }
}

void validate_report(const json& report, const std::string& file) {
  check_depth(report, file);
  valijson::Validator validator;
  valijson::adapters::NlohmannJsonAdapter adapter(report);
  if (validator.validate(report_schema(), adapter, nullptr)) return;  // fast path: stops at no error
  valijson::ValidationResults results;
  validator.validate(report_schema(), adapter, &results);
  valijson::ValidationResults::Error e;
  if (!results.popError(e)) throw InputError(file, "does not satisfy the report schema");
  throw InputError(file, wording(report, e));
}

void validate_gbench(const json& doc, const std::string& file) {
  check_depth(doc, file);
  auto bad = [&](const std::string& at, const std::string& msg) { return InputError(file, at + ": " + msg); };
  auto typed = [&](const json& o, const std::string& at, const char* key, const char* type, bool required) {
    const std::string p = json_path_member(at, key);
    if (!o.contains(key)) {
      if (required) throw bad(at, std::string("missing required key \"") + key + "\"");
      return;
    }
    if (!has_type(o[key], type)) throw bad(p, "expected " + type_phrase(type) + ", got " + describe_value(o[key]));
  };
  if (!doc.is_object()) throw bad("$", "expected an object, got " + describe_value(doc));
  typed(doc, "$", "benchmarks", "array", true);
  if (doc.contains("context")) {
    typed(doc, "$", "context", "object", false);
    for (const char* k : {"executable", "date", "host_name"}) typed(doc["context"], "$.context", k, "string", false);
  }
  const json& bs = doc["benchmarks"];
  for (size_t i = 0; i < bs.size(); ++i) {
    const std::string at = json_path_index("$.benchmarks", i);
    const json& b = bs[i];
    if (!b.is_object()) throw bad(at, "expected an object, got " + describe_value(b));
    typed(b, at, "name", "string", true);
    for (const char* k : {"run_name", "run_type", "error_message", "aggregate_name"}) typed(b, at, k, "string", false);
    typed(b, at, "error_occurred", "boolean", false);
    if (b.contains("time_unit")) {
      typed(b, at, "time_unit", "string", false);
      const std::string u = b["time_unit"];
      if (u != "ns" && u != "us" && u != "ms" && u != "s")
        throw bad(at + ".time_unit",
                  "expected one of \"ns\", \"us\", \"ms\", \"s\", got " + describe_value(b["time_unit"]));
    }
    const bool timed =
        b.value("run_type", std::string("iteration")) != "aggregate" && !b.value("error_occurred", false);
    for (const char* k : {"real_time", "cpu_time"}) typed(b, at, k, "number", timed);
  }
}

}  // namespace fb
