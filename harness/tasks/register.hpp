#pragma once
// Registers every component of harness/tasks/ (defined in harness/tasks/register.cpp).
#include "harness/core/registry.hpp"

namespace fb {

void register_tasks(Registry& r);

}  // namespace fb
