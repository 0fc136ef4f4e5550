#pragma once
// Registers every component of detectors/ (defined in detectors/register.cpp).
#include "harness/core/registry.hpp"

namespace fb {

void register_detectors(Registry& r);

}  // namespace fb
