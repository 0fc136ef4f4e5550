# harness/app: suites, the runner, the built-in registration and the CLI.
add_library(featbench_app STATIC
  suite.cpp
  runner.cpp
  builtin.cpp
)
target_link_libraries(featbench_app PUBLIC featbench_tasks featbench_reports)
target_compile_options(featbench_app PRIVATE -Wall -Wextra)

add_executable(featbench main.cpp)
target_link_libraries(featbench PRIVATE featbench_app CLI11::CLI11)
target_compile_options(featbench PRIVATE -Wall -Wextra)
set_target_properties(featbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
