#pragma once
#include <featbench/featbench.hpp>

// Adds shi-tomasi (detector2d) and mean-grid (descriptor2d) to a registry.
void add_own_components(fb::Registry& r);
