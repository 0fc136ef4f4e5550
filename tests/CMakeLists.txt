include(GoogleTest)
add_executable(featbench_tests
  test_geometry.cpp
  test_harris.cpp
  test_repeatability.cpp
  test_registry_suite.cpp
  test_report_runner.cpp
  test_transforms.cpp
  test_opencv_evaluation.cpp
  test_descriptors.cpp
  test_3d.cpp
  test_pcl_direct.cpp
  test_compare.cpp
  test_table_plot.cpp
  test_html.cpp
  test_edges.cpp
  test_hmm.cpp
  test_places.cpp
  test_classification3d.cpp
  test_cgal_classification.cpp
  test_determinism.cpp
  test_output_safety.cpp
  test_untrusted_reports.cpp
  test_bad_input.cpp
  test_metric_decls.cpp
  test_external_commands.cpp
)
target_link_libraries(featbench_tests PRIVATE featbench_app GTest::gtest_main pcl_common pcl_features pcl_search pcl_kdtree pcl_io)
# The test files that call PCL directly (featbench's wrappers and its cloud reader against PCL).
set_source_files_properties(test_pcl_direct.cpp test_bad_input.cpp PROPERTIES INCLUDE_DIRECTORIES "${FB_PCL_CONFIG_DIR}")
target_compile_definitions(featbench_tests PRIVATE FB_CLI_PATH="$<TARGET_FILE:featbench>" FB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FB_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(featbench_tests featbench)
gtest_discover_tests(featbench_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
# The layering rule (tests/check_layers.cmake): a wrong-way #include fails CI.
add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
