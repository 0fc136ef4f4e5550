// Explicit registration of every built-in component (no static initialisers:
// the linker would drop them from the static libraries): one call into each
// folder's register file. A new component is added in its folder's
// register.cpp, never here.
#include "harness/app/builtin.hpp"

#include "classifiers/register.hpp"
#include "datasets/register.hpp"
#include "descriptors/register.hpp"
#include "detectors/register.hpp"
#include "harness/tasks/register.hpp"

namespace fb {

void register_builtin_components(Registry& r) {
  register_datasets(r);
  register_detectors(r);
  register_descriptors(r);
  register_classifiers(r);
  register_tasks(r);
}

std::vector<OptionalComponent> builtin_optional_components() {
  std::vector<OptionalComponent> out;
  for (const auto* t : {&optional_datasets(), &optional_detectors(), &optional_descriptors(), &optional_classifiers()})
    out.insert(out.end(), t->begin(), t->end());
  return out;
}

const Registry& builtin_registry() {
  static const Registry r = [] {
    Registry reg;
    register_builtin_components(reg);
    return reg;
  }();
  return r;
}

}  // namespace fb
