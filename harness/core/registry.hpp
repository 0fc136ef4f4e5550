#pragma once
// The component registry: stable string names -> declared parameters + a typed
// factory. Typed interfaces (Detector2D, Transform2D, ImageDataset, Task, ...)
// sit underneath; this string-keyed registry sits on top. Registration is
// explicit (register_builtin_components in harness/app/builtin.cpp), never by static
// initialisers inside the static library, which the linker would drop.
#include <any>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "harness/core/errors.hpp"
#include "harness/core/params.hpp"

namespace fb {

// Kind<I>::name is the registry kind of interface I ("detector2d", ...).
template <class I>
struct Kind;

struct ComponentInfo {
  std::string name;    // stable, e.g. "harris", "sift.opencv"
  std::string kind;    // "detector2d", "transform2d", "dataset2d", "task", ...
  std::string doc;     // one line
  std::string origin;  // "native" or the wrapped library ("opencv", "pcl", "cgal")
  ParamSchema params;
  // Optional cross-field check on resolved parameters; throws InputError(path, ...).
  std::function<void(const ParamSet&, const std::string& path)> check;
  json extra = json::object();  // kind-specific metadata (e.g. a transform's level range)
  json to_json() const;
};

// A component named in a suite, with its resolved parameters.
struct ComponentRef {
  std::string name;
  ParamSet params;
  // Canonical text of name and parameters, used in case ids and report keys.
  std::string key() const;
  json to_json() const { return json{{"name", name}, {"params", params.values()}}; }
};

class Registry {
 public:
  template <class I>
  void add(ComponentInfo info, std::function<std::unique_ptr<I>(const ParamSet&)> make) {
    info.kind = Kind<I>::name;
    add_entry(std::move(info), std::any(std::move(make)));
  }

  template <class I>
  std::unique_ptr<I> create(const ComponentRef& ref) const {
    const Entry& e = entry(ref.name, Kind<I>::name);
    return std::any_cast<const std::function<std::unique_ptr<I>(const ParamSet&)>&>(e.factory)(ref.params);
  }

  // Resolves a reference from a suite: "name" or {"name": ..., "params": {...}}.
  // Throws InputError naming `path` for an unknown name (with the closest
  // registered names of that kind), a component of another kind, unknown keys,
  // or bad parameters.
  ComponentRef resolve(const json& j, const std::string& kind, const std::string& path) const;

  // Names are unique within a kind ("sift.opencv" is both a detector2d and a
  // descriptor2d).
  const ComponentInfo* find(const std::string& name, const std::string& kind) const;
  // Every kind that has a component of this name.
  std::vector<std::string> kinds_of(const std::string& name) const;
  std::vector<const ComponentInfo*> list(const std::string& kind = "") const;
  std::vector<std::string> names(const std::string& kind = "") const;

 private:
  struct Entry {
    ComponentInfo info;
    std::any factory;
  };
  void add_entry(ComponentInfo info, std::any factory);
  const Entry& entry(const std::string& name, const std::string& kind) const;
  std::map<std::pair<std::string, std::string>, Entry> entries_;  // (kind, name)
};

// The registry of every built-in component (built once, thread-safe).
const Registry& builtin_registry();
// Adds every built-in component to `r`; defined in harness/app/builtin.cpp.
void register_builtin_components(Registry& r);

}  // namespace fb
