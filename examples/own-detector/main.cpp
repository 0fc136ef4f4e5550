// A user-owned featbench: every built-in component, the user's own beside
// them, and every subcommand (list, run, validate, compare, table, plot, html).
#include <featbench/featbench.hpp>

#include "own_components.hpp"

int main(int argc, char** argv) {
  fb::Registry registry;
  fb::register_builtin_components(registry);
  add_own_components(registry);
  return fb::run_cli(argc, argv, registry);
}
