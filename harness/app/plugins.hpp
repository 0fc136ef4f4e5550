#pragma once
// Loading run-time plugins (harness/core/plugin.hpp) into a registry.
#include <string>
#include <utility>
#include <vector>

#include "harness/core/registry.hpp"

namespace fb {

// Loads the plugin `spec` (a path, or a bare name searched in
// $FEATBENCH_PLUGIN_PATH as NAME, libNAME.so and NAME.so) into `reg`; `where`
// names the option or suite field that asked for it. Returns (and notes in
// reg.plugins()) {"path", "sha256", "abi", "components"}; a plugin already
// loaded (same real path) is not loaded twice. Throws InputError naming the
// file and the reason: missing, not a shared library, not a featbench plugin,
// built for another plugin ABI, or registering a name that already exists.
json load_plugin(const std::string& spec, const std::string& where, Registry& reg);

// The "plugins" of a suite file, each (path resolved against the suite's
// folder, "$.plugins[i]"), without resolving anything else; empty when the
// suite names none. Malformed JSON or a non-string entry is an InputError.
std::vector<std::pair<std::string, std::string>> suite_plugin_list(const std::string& suite_path);

}  // namespace fb
