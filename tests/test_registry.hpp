#pragma once
// The built-in registry plus one component a test defines (a detector that
// throws, a transform that writes into its input, ...).
#include <memory>
#include <string>

#include "harness/app/builtin.hpp"
#include "harness/core/registry.hpp"

namespace fbtest {

// Every built-in component, and C registered as interface I under `name`;
// `extra` goes to ComponentInfo::extra (a transform's "level", a role).
template <class I, class C>
fb::Registry builtin_plus(const std::string& name, const std::string& doc, const fb::json& extra = fb::json::object()) {
  fb::Registry reg;
  fb::register_builtin_components(reg);
  fb::ComponentInfo info;
  info.name = name;
  info.doc = doc;
  info.origin = "native";
  for (auto it = extra.begin(); it != extra.end(); ++it) info.extra[it.key()] = *it;
  reg.add<I>(info, [](const fb::ParamSet&) { return std::make_unique<C>(); });
  return reg;
}

}  // namespace fbtest
