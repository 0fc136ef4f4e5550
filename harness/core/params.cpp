#include "harness/core/params.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "harness/core/errors.hpp"

namespace fb {

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::String: return "string";
    case ParamType::Enum: return "enum";
  }
  return "?";
}

json ParamSpec::to_json() const {
  json j{{"name", name}, {"type", to_string(type)}, {"default", default_value}, {"doc", doc}};
  if (min) j["min"] = *min;
  if (max) j["max"] = *max;
  if (!choices.empty()) j["choices"] = choices;
  return j;
}

const json& ParamSet::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw std::logic_error("parameter '" + name + "' is not declared");
  return *it;
}
bool ParamSet::get_bool(const std::string& name) const { return at(name).get<bool>(); }
int ParamSet::get_int(const std::string& name) const { return at(name).get<int>(); }
double ParamSet::get_double(const std::string& name) const { return at(name).get<double>(); }
std::string ParamSet::get_string(const std::string& name) const { return at(name).get<std::string>(); }

ParamSchema& ParamSchema::add_bool(std::string name, bool def, std::string doc) {
  specs_.push_back({std::move(name), ParamType::Bool, def, std::nullopt, std::nullopt, {}, std::move(doc)});
  return *this;
}
ParamSchema& ParamSchema::add_int(std::string name, int def, std::optional<double> min, std::optional<double> max,
                                  std::string doc) {
  specs_.push_back({std::move(name), ParamType::Int, def, min, max, {}, std::move(doc)});
  return *this;
}
ParamSchema& ParamSchema::add_double(std::string name, double def, std::optional<double> min, std::optional<double> max,
                                     std::string doc) {
  specs_.push_back({std::move(name), ParamType::Double, def, min, max, {}, std::move(doc)});
  return *this;
}
ParamSchema& ParamSchema::add_enum(std::string name, std::string def, std::vector<std::string> choices,
                                   std::string doc) {
  specs_.push_back(
      {std::move(name), ParamType::Enum, def, std::nullopt, std::nullopt, std::move(choices), std::move(doc)});
  return *this;
}
ParamSchema& ParamSchema::add_string(std::string name, std::string def, std::string doc) {
  specs_.push_back({std::move(name), ParamType::String, def, std::nullopt, std::nullopt, {}, std::move(doc)});
  return *this;
}

ParamSchema& ParamSchema::add(ParamSpec spec) {
  specs_.push_back(std::move(spec));
  return *this;
}

const ParamSpec* ParamSchema::find(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

json ParamSchema::to_json() const {
  json a = json::array();
  for (const auto& s : specs_) a.push_back(s.to_json());
  return a;
}

static std::string fmt_num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

ParamSet ParamSchema::resolve(const json& given, const std::string& path) const {
  json out = json::object();
  std::set<std::string> given_names;
  if (!given.is_null() && !given.is_object())
    throw InputError(path, "expected an object of parameters, got " + given.dump());
  if (given.is_object()) {
    for (auto it = given.begin(); it != given.end(); ++it) {
      const std::string where = path + "." + it.key();
      const ParamSpec* s = find(it.key());
      if (!s) {
        std::vector<std::string> names;
        for (const auto& sp : specs_) names.push_back(sp.name);
        std::string msg = "unknown parameter '" + it.key() + "'";
        auto near = closest_names(it.key(), names);
        if (!near.empty()) {
          msg += " (closest: ";
          for (size_t i = 0; i < near.size(); ++i) msg += (i ? ", " : "") + near[i];
          msg += ")";
        } else if (names.empty()) {
          msg += " (this component takes no parameters)";
        }
        throw InputError(where, msg);
      }
      const json& v = it.value();
      json value;
      switch (s->type) {
        case ParamType::Bool:
          if (!v.is_boolean()) throw InputError(where, "expected bool, got " + v.dump());
          value = v;
          break;
        case ParamType::Int: {
          if (!v.is_number_integer()) {
            // Accept 3.0 as 3, never 3.5.
            if (v.is_number_float() && std::isfinite(v.get<double>()) &&
                std::floor(v.get<double>()) == v.get<double>() && std::fabs(v.get<double>()) < 2e9)
              value = static_cast<int>(v.get<double>());
            else throw InputError(where, "expected int, got " + v.dump());
          } else {
            if (v.get<long long>() > 2147483647LL || v.get<long long>() < -2147483648LL)
              throw InputError(where, "value " + v.dump() + " does not fit an int");
            value = v.get<int>();
          }
          break;
        }
        case ParamType::Double:
          if (!v.is_number()) throw InputError(where, "expected number, got " + v.dump());
          value = v.get<double>();
          break;
        case ParamType::String:
          if (!v.is_string()) throw InputError(where, "expected string, got " + v.dump());
          value = v;
          break;
        case ParamType::Enum: {
          if (!v.is_string())
            throw InputError(where, "expected one of the strings of " + json(s->choices).dump() + ", got " + v.dump());
          auto c = std::find(s->choices.begin(), s->choices.end(), v.get<std::string>());
          if (c == s->choices.end())
            throw InputError(where, "value " + v.dump() + " is not one of " + json(s->choices).dump());
          value = v;
          break;
        }
      }
      if (s->type == ParamType::Int || s->type == ParamType::Double) {
        double d = value.get<double>();
        if ((s->min && d < *s->min) || (s->max && d > *s->max)) {
          throw InputError(where, "value " + v.dump() + " out of range [" + (s->min ? fmt_num(*s->min) : "-inf") +
                                      ", " + (s->max ? fmt_num(*s->max) : "inf") + "]");
        }
      }
      out[it.key()] = value;
      given_names.insert(it.key());
    }
  }
  for (const auto& s : specs_)
    if (!out.contains(s.name)) out[s.name] = s.default_value;
  return ParamSet(std::move(out), std::move(given_names));
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::vector<std::string> closest_names(const std::string& name, const std::vector<std::string>& candidates, size_t n) {
  std::vector<std::pair<size_t, std::string>> scored;
  for (const auto& c : candidates) {
    size_t d = edit_distance(name, c);
    // A candidate that contains the name (or the reverse) is a good suggestion too.
    if (c.find(name) != std::string::npos || name.find(c) != std::string::npos) d = std::min<size_t>(d, 1);
    if (d <= std::max<size_t>(3, name.size() / 2)) scored.emplace_back(d, c);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (size_t i = 0; i < scored.size() && i < n; ++i) out.push_back(scored[i].second);
  return out;
}

}  // namespace fb
