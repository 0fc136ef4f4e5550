#pragma once
// Registers every component of descriptors/ (defined in descriptors/register.cpp).
#include "harness/core/registry.hpp"

namespace fb {

void register_descriptors(Registry& r);
// The components of this folder's optional parts (README: Build options),
// whether built or not (the registry test checks the table against the build).
const std::vector<OptionalComponent>& optional_descriptors();

}  // namespace fb
