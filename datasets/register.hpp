#pragma once
// Registers every component of datasets/ (defined in datasets/register.cpp).
#include "harness/core/registry.hpp"

namespace fb {

void register_datasets(Registry& r);
// The components of this folder's optional parts (README: Build options),
// whether built or not (the registry test checks the table against the build).
const std::vector<OptionalComponent>& optional_datasets();

}  // namespace fb
