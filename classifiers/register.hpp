#pragma once
// Registers every component of classifiers/ (defined in classifiers/register.cpp).
#include "harness/core/registry.hpp"

namespace fb {

void register_classifiers(Registry& r);

}  // namespace fb
