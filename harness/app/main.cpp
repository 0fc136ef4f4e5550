// The featbench executable: the built-in components and the command line
// (harness/app/cli.hpp). A user's own main does the same with its components added.
#include "harness/app/builtin.hpp"
#include "harness/app/cli.hpp"

int main(int argc, char** argv) {
  fb::Registry registry;
  fb::register_builtin_components(registry);
  return fb::run_cli(argc, argv, registry);
}
