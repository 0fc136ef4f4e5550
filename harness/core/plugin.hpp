#pragma once
// Run-time plugins: a shared library that adds components to featbench's
// registry, loaded with `featbench run SUITE --plugin libmine.so` (or a suite's
// "plugins" list). A plugin exports two C functions, which FEATBENCH_PLUGIN
// defines:
//
//   #include "harness/core/plugin.hpp"
//   static void add_mine(fb::Registry& r) { r.add<fb::Detector2D>(info, make); }
//   FEATBENCH_PLUGIN(add_mine)
//
// The loader (harness/app/plugins.cpp) checks the ABI version the plugin was
// built against before calling it, and refuses a plugin that registers a name
// its kind already has.
#include "harness/core/registry.hpp"
#include "harness/core/version.hpp"

#define FEATBENCH_PLUGIN_ABI_SYMBOL "featbench_plugin_abi_version"
#define FEATBENCH_PLUGIN_REGISTER_SYMBOL "featbench_plugin_register"

#define FEATBENCH_PLUGIN(register_fn)                                                                   \
  extern "C" __attribute__((visibility("default"))) int featbench_plugin_abi_version() {                \
    return FEATBENCH_ABI_VERSION;                                                                       \
  }                                                                                                     \
  extern "C" __attribute__((visibility("default"))) void featbench_plugin_register(::fb::Registry* r) { \
    register_fn(*r);                                                                                    \
  }
