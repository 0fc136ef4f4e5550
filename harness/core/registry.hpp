#pragma once
// The component registry: stable string names -> declared parameters + a typed
// factory. Typed interfaces (Detector2D, Transform2D, ImageDataset, Task, ...)
// sit underneath; this string-keyed registry sits on top, and each entry knows
// the C++ interface it builds. Registration is explicit (each folder's
// register file, called from harness/app/builtin.cpp), never by static
// initialisers inside the static libraries, which the linker would drop.
#include <any>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <typeindex>
#include <vector>

#include "harness/core/errors.hpp"
#include "harness/core/kind.hpp"
#include "harness/core/params.hpp"

namespace fb {

// Kind<I> (harness/core/kind.hpp): ::name is the registry kind of interface I
// ("detector2d", ...); ::what names the interface in a sentence ("2D
// detector", "label smoother"): several interfaces may share a kind (the
// classifier3d roles).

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

// A built-in component of an optional part (README: Build options): its kind,
// name and part ("pcl", "cgal": harness/core/build_options.hpp). Each
// folder's register.cpp keeps the table of its own, next to the calls that
// register them when the part is built; when it is not, it names them with
// Registry::add_not_built.
struct OptionalComponent {
  const char* kind;
  const char* name;
  const char* part;
};

// A component named in a suite, with its resolved parameters.
struct ComponentRef {
  std::string name;
  ParamSet params;
  // Display alias from the suite ({"name": ..., "as": "Harris σ=2"}): used in
  // legends, tables and summaries, never in case ids or pairing.
  std::string alias;
  // Canonical text of name and parameters, used in case ids and report keys.
  std::string key() const;
  json to_json() const {
    json j{{"name", name}, {"params", params.values()}};
    if (!alias.empty()) j["as"] = alias;
    return j;
  }
};

class Registry {
 public:
  // A factory gets the resolved parameters and the registry it is called
  // from, so that a component built of other components (a place recognizer
  // of a detector and a descriptor) asks the same registry, never a global one.
  template <class I>
  using Factory = std::function<std::unique_ptr<I>(const ParamSet&, const Registry&)>;

  // `make` is callable as make(params) or make(params, registry).
  template <class I, class F>
  void add(ComponentInfo info, F make) {
    info.kind = Kind<I>::name;
    Factory<I> f;
    if constexpr (std::is_invocable_v<F&, const ParamSet&, const Registry&>) f = std::move(make);
    else f = [m = std::move(make)](const ParamSet& p, const Registry&) { return m(p); };
    Erased erased = [f](const ParamSet& p, const Registry& r) { return std::shared_ptr<const void>(f(p, r)); };
    add_entry(std::move(info), std::type_index(typeid(I)), Kind<I>::what, std::any(std::move(f)), std::move(erased));
  }

  // Builds `ref` as an I. Throws std::invalid_argument with a sentence
  // ("mrf.alpha-expansion is a label smoother, not a polygon classifier") when
  // the entry builds another interface; check suites with require<I> first.
  template <class I>
  std::unique_ptr<I> create(const ComponentRef& ref) const {
    const Entry& e = entry(ref.name, Kind<I>::name);
    if (e.type != std::type_index(typeid(I))) throw std::invalid_argument(wrong_interface(e, Kind<I>::what));
    return std::any_cast<const Factory<I>&>(e.factory)(ref.params, *this);
  }
  // Builds any entry through its own interface (for "every component builds" checks).
  std::shared_ptr<const void> build(const ComponentRef& ref, const std::string& kind) const;

  // Throws InputError naming `path` unless `name` (of I's kind) builds an I.
  template <class I>
  void require(const std::string& name, const std::string& path) const {
    const Entry& e = entry(name, Kind<I>::name);
    if (e.type != std::type_index(typeid(I))) throw InputError(path, wrong_interface(e, Kind<I>::what));
  }
  // resolve() for interface I: its kind, and require<I> on the name.
  template <class I>
  ComponentRef resolve_as(const json& j, const std::string& path) const {
    ComponentRef ref = resolve(j, Kind<I>::name, path);
    require<I>(ref.name, j.is_object() ? path + ".name" : path);
    return ref;
  }
  // The interface an entry builds, in words ("label smoother"); nullptr if none.
  const char* interface_of(const std::string& name, const std::string& kind) const;

  // Resolves a reference from a suite: "name" or {"name": ..., "params": {...}}.
  // Throws InputError naming `path` for an unknown name (with the closest
  // registered names of that kind), a component of another kind, unknown keys,
  // or bad parameters.
  ComponentRef resolve(const json& j, const std::string& kind, const std::string& path) const;

  // Notes each component of `table` whose part this build does not have:
  // resolve() then says "'<name>' needs featbench built with <option>=ON"
  // instead of "unknown". A component registered under that name (a plugin's)
  // still resolves. Throws std::logic_error for a part not in kOptionalParts.
  void note_not_built(const std::vector<OptionalComponent>& table);
  // The option that builds component `name` of `kind` (noted by
  // add_not_built), or "" when it is registered or not an optional one.
  std::string not_built_option(const std::string& name, const std::string& kind) const;

  // Names are unique within a kind ("sift.opencv" is both a detector2d and a
  // descriptor2d).
  const ComponentInfo* find(const std::string& name, const std::string& kind) const;
  // Every kind that has a component of this name.
  std::vector<std::string> kinds_of(const std::string& name) const;
  std::vector<const ComponentInfo*> list(const std::string& kind = "") const;
  std::vector<std::string> names(const std::string& kind = "") const;

  // Calls add(*this); every component it adds gets origin `origin`
  // ("plugin:FILE"), and a name its kind already has is an InputError naming
  // `origin` (a built-in component is never replaced). Returns "kind name" of
  // each component added.
  std::vector<std::string> add_from(const std::string& origin, const std::function<void(Registry&)>& add);
  // What add_from() loaded, for the report's provenance: {"path", "sha256",
  // "abi", "components"} per plugin (harness/app/plugins.cpp fills it).
  void note_plugin(json info) { plugins_.push_back(std::move(info)); }
  const json& plugins() const { return plugins_; }

 private:
  using Erased = std::function<std::shared_ptr<const void>(const ParamSet&, const Registry&)>;
  struct Entry {
    ComponentInfo info;
    std::type_index type;
    const char* what;
    std::any factory;
    Erased erased;
  };
  void add_entry(ComponentInfo info, std::type_index type, const char* what, std::any factory, Erased erased);
  const Entry& entry(const std::string& name, const std::string& kind) const;
  static std::string wrong_interface(const Entry& e, const char* wanted);
  std::map<std::pair<std::string, std::string>, Entry> entries_;          // (kind, name)
  std::map<std::pair<std::string, std::string>, std::string> not_built_;  // (kind, name) -> option
  std::string adding_origin_;                                             // non-empty inside add_from()
  std::vector<std::string> added_;
  json plugins_ = json::array();
};

}  // namespace fb
