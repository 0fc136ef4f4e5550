#pragma once
// The built-in components: every folder's register function, called in turn.
#include "harness/core/registry.hpp"

namespace fb {

// Adds every built-in component to `r` (harness/app/builtin.cpp).
void register_builtin_components(Registry& r);
// The built-in components of the optional parts (README: Build options),
// built or not: each folder's table (optional_detectors(), ...) in turn.
std::vector<OptionalComponent> builtin_optional_components();
// The registry of every built-in component (built once, thread-safe). Only
// harness/app and the programs above it (tests, bench, fuzz) use it; a
// component or task uses the registry it was given.
const Registry& builtin_registry();

}  // namespace fb
