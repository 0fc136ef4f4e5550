// The same components as a run-time plugin: featbench run SUITE --plugin libown_plugin.so
#include <featbench/featbench.hpp>

#include "own_components.hpp"

FEATBENCH_PLUGIN(add_own_components)
