#pragma once
// Parameters bound to the fields of a component's options struct, declared
// once (as COLMAP's option manager and OpenCV 2.4's addParam do): the default
// is the field's value in a default-constructed options struct, the range and
// the doc are written beside the binding, and decode() fills the struct from
// resolved parameters. Enum parameters decode through a typed table, never a
// chain of string comparisons.
//
//   struct HarrisOptions { double sigma_d = 1.0; CornerSelection selection; };
//   const ParamBinding<HarrisOptions>& harris_params() {
//     static const auto b = ParamBinding<HarrisOptions>()
//         .number("sigma_d", &HarrisOptions::sigma_d, 0.3, 10.0, "derivative scale (px)")
//         .nest(&HarrisOptions::selection, corner_selection_params());
//     return b;
//   }
//   info.params = harris_params().schema();
//   ... HarrisOptions o = harris_params().decode(p);
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "harness/core/errors.hpp"
#include "harness/core/params.hpp"

namespace fb {

// The names of an enum's values, in the order the schema lists them.
template <class E>
using EnumTable = std::vector<std::pair<std::string, E>>;

template <class O>
class ParamBinding {
 public:
  using Range = std::optional<double>;

  ParamBinding& number(std::string name, double O::*f, Range min, Range max, std::string doc) {
    schema_.add_double(name, O{}.*f, min, max, std::move(doc));
    setters_.push_back([name, f](const ParamSet& p, O& o) { o.*f = p.get_double(name); });
    return *this;
  }
  ParamBinding& number(std::string name, float O::*f, Range min, Range max, std::string doc) {
    schema_.add_double(name, static_cast<double>(O{}.*f), min, max, std::move(doc));
    setters_.push_back([name, f](const ParamSet& p, O& o) { o.*f = static_cast<float>(p.get_double(name)); });
    return *this;
  }
  ParamBinding& integer(std::string name, int O::*f, Range min, Range max, std::string doc) {
    schema_.add_int(name, O{}.*f, min, max, std::move(doc));
    setters_.push_back([name, f](const ParamSet& p, O& o) { o.*f = p.get_int(name); });
    return *this;
  }
  // An int member of a field of O (cv::Size::width of a size field, say).
  template <class S>
  ParamBinding& integer(std::string name, S O::*outer, int S::*inner, Range min, Range max, std::string doc) {
    schema_.add_int(name, O{}.*outer.*inner, min, max, std::move(doc));
    setters_.push_back([name, outer, inner](const ParamSet& p, O& o) { o.*outer.*inner = p.get_int(name); });
    return *this;
  }
  ParamBinding& flag(std::string name, bool O::*f, std::string doc) {
    schema_.add_bool(name, O{}.*f, std::move(doc));
    setters_.push_back([name, f](const ParamSet& p, O& o) { o.*f = p.get_bool(name); });
    return *this;
  }
  ParamBinding& text(std::string name, std::string O::*f, std::string doc) {
    schema_.add_string(name, O{}.*f, std::move(doc));
    setters_.push_back([name, f](const ParamSet& p, O& o) { o.*f = p.get_string(name); });
    return *this;
  }
  // An enum parameter: its choices are the table's names, its default the
  // name of the field's default value.
  template <class E>
  ParamBinding& choice(std::string name, E O::*f, EnumTable<E> table, std::string doc) {
    std::vector<std::string> names;
    std::optional<std::string> def;
    for (const auto& [n, v] : table) {
      names.push_back(n);
      if (v == O{}.*f && !def) def = n;
    }
    if (!def) throw std::logic_error("parameter '" + name + "': the default is not in its table");
    schema_.add_enum(name, *def, names, std::move(doc));
    setters_.push_back([name, f, table](const ParamSet& p, O& o) {
      const std::string v = p.get_string(name);
      for (const auto& [n, e] : table)
        if (n == v) {
          o.*f = e;
          return;
        }
      precondition_failed("parameter '" + name + "': '" + v + "' is not one of its choices");
    });
    return *this;
  }
  // The parameters of a nested options struct S (its binding's schema, in order).
  template <class S>
  ParamBinding& nest(S O::*f, const ParamBinding<S>& sub) {
    for (const ParamSpec& s : sub.schema().specs()) schema_.add(s);
    setters_.push_back([f, sub](const ParamSet& p, O& o) { o.*f = sub.decode(p); });
    return *this;
  }
  const ParamSchema& schema() const { return schema_; }
  // Starts from a default-constructed O: fields without a parameter keep their defaults.
  O decode(const ParamSet& p) const {
    O o{};
    for (const auto& s : setters_) s(p, o);
    return o;
  }

 private:
  ParamSchema schema_;
  std::vector<std::function<void(const ParamSet&, O&)>> setters_;
};

}  // namespace fb
