// A plugin that says it was built for another plugin ABI (tests/test_plugins.cpp).
#include <featbench/featbench.hpp>

extern "C" __attribute__((visibility("default"))) int featbench_plugin_abi_version() {
  return FEATBENCH_ABI_VERSION + 1000;
}
extern "C" __attribute__((visibility("default"))) void featbench_plugin_register(fb::Registry*) {}
