# featbench_add_plugin(NAME src...): a run-time plugin (a MODULE library that
# exports FEATBENCH_PLUGIN's entry points, harness/core/plugin.hpp), loaded
# with `featbench run SUITE --plugin $<TARGET_FILE:NAME>`.
function(featbench_add_plugin name)
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE featbench::featbench)
  # Only the two entry points need to be visible.
  set_target_properties(${name} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()
