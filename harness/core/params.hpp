#pragma once
// Declared component parameters: a schema (name, type, default, range, doc) and
// the resolved, validated values a component is built from. Every component
// declares its schema; suites are checked against it before anything runs, so a
// typo never falls back to a default.
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace fb {

using json = nlohmann::json;

enum class ParamType { Bool, Int, Double, String, Enum };
const char* to_string(ParamType t);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  json default_value;
  std::optional<double> min;         // inclusive
  std::optional<double> max;         // inclusive
  std::vector<std::string> choices;  // Enum only
  std::string doc;
  json to_json() const;
};

// Resolved values: every declared parameter present, typed and in range.
class ParamSet {
 public:
  ParamSet() : values_(json::object()) {}
  ParamSet(json values, std::set<std::string> given) : values_(std::move(values)), given_(std::move(given)) {}
  bool get_bool(const std::string& name) const;
  int get_int(const std::string& name) const;
  double get_double(const std::string& name) const;
  std::string get_string(const std::string& name) const;  // String and Enum
  bool given(const std::string& name) const { return given_.count(name) != 0; }
  const json& values() const { return values_; }

 private:
  const json& at(const std::string& name) const;
  json values_;
  std::set<std::string> given_;
};

class ParamSchema {
 public:
  ParamSchema& add_bool(std::string name, bool def, std::string doc);
  ParamSchema& add_int(std::string name, int def, std::optional<double> min, std::optional<double> max,
                       std::string doc);
  ParamSchema& add_double(std::string name, double def, std::optional<double> min, std::optional<double> max,
                          std::string doc);
  ParamSchema& add_enum(std::string name, std::string def, std::vector<std::string> choices, std::string doc);
  ParamSchema& add_string(std::string name, std::string def, std::string doc);
  ParamSchema& add(ParamSpec spec);  // as declared (harness/core/options.hpp nests schemas)

  // Checks `given` (a JSON object or null) against the schema and fills in the
  // defaults. Throws InputError naming `path` (e.g. "$.tasks[0].detectors[1].params")
  // for an unknown parameter, a wrong type or a value out of range.
  ParamSet resolve(const json& given, const std::string& path) const;
  ParamSet defaults() const { return resolve(json::object(), ""); }
  const std::vector<ParamSpec>& specs() const { return specs_; }
  const ParamSpec* find(const std::string& name) const;
  json to_json() const;

 private:
  std::vector<ParamSpec> specs_;
};

// Levenshtein distance, for "did you mean" suggestions.
size_t edit_distance(const std::string& a, const std::string& b);
// Up to n candidates closest to `name`, best first.
std::vector<std::string> closest_names(const std::string& name, const std::vector<std::string>& candidates,
                                       size_t n = 3);

}  // namespace fb
