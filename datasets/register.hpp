#pragma once
// Registers every component of datasets/ (defined in datasets/register.cpp).
#include "harness/core/registry.hpp"

namespace fb {

void register_datasets(Registry& r);

}  // namespace fb
