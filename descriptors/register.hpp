#pragma once
// Registers every component of descriptors/ (defined in descriptors/register.cpp).
#include "harness/core/registry.hpp"

namespace fb {

void register_descriptors(Registry& r);

}  // namespace fb
