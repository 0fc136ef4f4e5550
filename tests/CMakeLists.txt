include(GoogleTest)
find_package(SQLite3 REQUIRED)  # test_history.cpp reads the history database directly
add_executable(featbench_tests
  test_geometry.cpp
  test_harris.cpp
  test_repeatability.cpp
  test_timing.cpp
  test_registry_suite.cpp
  test_report_runner.cpp
  test_transforms.cpp
  test_opencv_evaluation.cpp
  test_descriptors.cpp
  test_affine.cpp
  test_3d.cpp
  test_pcl_direct.cpp
  test_compare.cpp
  test_table_plot.cpp
  test_html.cpp
  test_edges.cpp
  test_hmm.cpp
  test_places.cpp
  test_classification3d.cpp
  test_labelled_cloud.cpp
  test_registration3d.cpp
  test_fragments3dmatch.cpp
  test_place_retrieval.cpp
  test_cgal_classification.cpp
  test_determinism.cpp
  test_output_safety.cpp
  test_untrusted_reports.cpp
  test_bad_input.cpp
  test_metric_decls.cpp
  test_plugins.cpp
  test_feature_files.cpp
  test_external_commands.cpp
  test_sequences.cpp
  test_stereo.cpp
  test_new_place.cpp
  test_retrieval.cpp
  test_overlay.cpp
  test_patches.cpp
  test_history.cpp
  test_cluster.cpp
)
target_link_libraries(featbench_tests PRIVATE featbench_app GTest::gtest_main SQLite::SQLite3)
# The test files that call PCL directly (featbench's wrappers and its cloud reader against PCL).
# Without PCL (FEATBENCH_WITH_PCL=OFF) they compile their tests as skipped, with the reason
# (tests/test_parts.hpp); so do the tests of CGAL's parts.
if(FEATBENCH_WITH_PCL)
  target_link_libraries(featbench_tests PRIVATE pcl_common pcl_features pcl_search pcl_kdtree pcl_io)
  set_source_files_properties(test_pcl_direct.cpp test_bad_input.cpp PROPERTIES INCLUDE_DIRECTORIES "${FB_PCL_CONFIG_DIR}")
endif()
# The HTML layout test in headless Chromium; OFF: skipped with the reason (setup.sh installs no chromium).
if(NOT FEATBENCH_WITH_BROWSER_TESTS)
  set_property(SOURCE test_html.cpp APPEND PROPERTY COMPILE_DEFINITIONS FB_NO_BROWSER_TESTS=1)
endif()
target_compile_definitions(featbench_tests PRIVATE FB_CLI_PATH="$<TARGET_FILE:featbench>" FB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FB_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(featbench_tests featbench)
# Each build's tests write their scratch files under the build directory
# (::testing::TempDir() reads TEST_TMPDIR), so two checkouts testing at once on
# one machine never remove each other's fixtures in a shared /tmp.
set(FB_TEST_TMPDIR ${CMAKE_CURRENT_BINARY_DIR}/tmp/)
file(MAKE_DIRECTORY ${FB_TEST_TMPDIR})
gtest_discover_tests(featbench_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "TEST_TMPDIR=${FB_TEST_TMPDIR}")
# The layering rule (tests/check_layers.cmake): a wrong-way #include fails CI.
add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)

# Run-time plugins for tests/test_plugins.cpp: the example's components as a
# plugin (examples/own-detector, built here as a user builds it), and broken ones.
include(${PROJECT_SOURCE_DIR}/cmake/featbench_plugin.cmake)
featbench_add_plugin(fbtest_own_plugin ${PROJECT_SOURCE_DIR}/examples/own-detector/plugin.cpp
  ${PROJECT_SOURCE_DIR}/examples/own-detector/own_components.cpp)
featbench_add_plugin(fbtest_abi_plugin plugins/abi_mismatch.cpp)
featbench_add_plugin(fbtest_dup_plugin plugins/duplicate.cpp)
add_library(fbtest_not_plugin MODULE plugins/not_a_plugin.cpp)
add_dependencies(featbench_tests fbtest_own_plugin fbtest_abi_plugin fbtest_dup_plugin fbtest_not_plugin)
target_compile_definitions(featbench_tests PRIVATE
  FB_OWN_PLUGIN="$<TARGET_FILE:fbtest_own_plugin>" FB_ABI_PLUGIN="$<TARGET_FILE:fbtest_abi_plugin>"
  FB_DUP_PLUGIN="$<TARGET_FILE:fbtest_dup_plugin>" FB_NOT_PLUGIN="$<TARGET_FILE:fbtest_not_plugin>")

# The installed package, consumed as a user does: cmake --install into a
# temporary prefix, examples/own-detector configured and built against it
# (user-owned main and plugin), a suite run with both, every installed header
# compiled on its own.
# The example is compiled with this build's compiler and sanitizer flags (an
# instrumented libfeatbench.so needs an instrumented program).
set(_fb_example_flags "")
if(FEATBENCH_SANITIZE STREQUAL "address")
  set(_fb_example_flags "-fsanitize=address,undefined -DEIGEN_MALLOC_ALREADY_ALIGNED=1")
elseif(FEATBENCH_SANITIZE STREQUAL "thread")
  set(_fb_example_flags "-fsanitize=thread")
endif()
add_test(NAME install_consumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh
  ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_consumer PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE
  ENVIRONMENT "FB_CXX=${CMAKE_CXX_COMPILER};FB_C=${CMAKE_C_COMPILER};FB_EXAMPLE_FLAGS=${_fb_example_flags}")
# Partial runs, shards, merge and resume end to end on suites/ci.json (README: Running on a cluster).
add_test(NAME cluster_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster_cli.sh $<TARGET_FILE:featbench>
  ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/cluster_cli)
set_tests_properties(cluster_cli PROPERTIES TIMEOUT 1800 RUN_SERIAL TRUE LABELS cluster)
# A single-node Slurm on localhost runs suites/ci.json as a 4-shard job array and a merge job
# (tests/slurm_cluster.sh; fails loudly when Slurm cannot start). ctest -L slurm
add_test(NAME slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh $<TARGET_FILE:featbench>
  ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/slurm)
set_tests_properties(slurm PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS "slurm;cluster")
# The Kubernetes Indexed Job and its merge Job (scripts/k8s/) parse and agree.
add_test(NAME k8s_manifest COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/k8s_manifest.py ${PROJECT_SOURCE_DIR})
set_tests_properties(k8s_manifest PROPERTIES LABELS cluster)
