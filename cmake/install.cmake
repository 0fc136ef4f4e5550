# `cmake --install`: libfeatbench.so, the featbench executable, the public
# headers under include/featbench/ (the core, every component interface, the
# task interface, the CLI entry point) and a CMake package, so that a user's
# project does find_package(featbench) and links featbench::featbench
# (README: Adding your own component). tests/install_consumer.cmake tests it
# the way users consume it: install into a temporary prefix, build
# examples/own-detector against it, run a suite.
include(CMakePackageConfigHelpers)

# The public headers, each with the project headers it includes (the closure is
# checked by the install test: every installed header compiles on its own).
set(FB_PUBLIC_HEADERS
  harness/core/build_info.hpp harness/core/errors.hpp harness/core/footprint.hpp harness/core/kind.hpp
  harness/core/options.hpp harness/core/params.hpp harness/core/plugin.hpp harness/core/registry.hpp
  harness/core/sha256.hpp harness/core/source.hpp harness/core/util.hpp
  harness/geometry/cloud3d.hpp
  datasets/images2d.hpp datasets/cloud3d.hpp datasets/transforms2d.hpp datasets/transforms3d.hpp
  datasets/edges2d.hpp datasets/places.hpp datasets/range_scan.hpp
  detectors/detector2d.hpp detectors/detector3d.hpp detectors/edge2d.hpp detectors/feature_io.hpp
  descriptors/descriptor2d.hpp descriptors/descriptor3d.hpp descriptors/matching.hpp
  classifiers/hmm.hpp classifiers/place_recognition.hpp classifiers/scan_classifier.hpp
  classifiers/scene_classifier.hpp
  harness/tasks/task.hpp
  harness/app/builtin.hpp harness/app/cli.hpp)
foreach(h ${FB_PUBLIC_HEADERS})
  get_filename_component(d ${h} DIRECTORY)
  install(FILES ${PROJECT_SOURCE_DIR}/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/featbench/${d} COMPONENT dev)
endforeach()
install(FILES ${CMAKE_BINARY_DIR}/generated/include/harness/core/version.hpp
  ${CMAKE_BINARY_DIR}/generated/include/harness/core/build_options.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/featbench/harness/core COMPONENT dev)
install(FILES ${PROJECT_SOURCE_DIR}/cmake/featbench.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/featbench COMPONENT dev)

install(TARGETS featbench_shared EXPORT featbenchTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS featbench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT featbenchTargets NAMESPACE featbench:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/featbench)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/featbenchConfig.cmake.in
  ${CMAKE_BINARY_DIR}/featbenchConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/featbench)
# Semantic versioning; while the major version is 0 a minor release may break,
# so a request for 0.1 accepts 0.1.x only.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_compat SameMinorVersion)
else()
  set(_compat SameMajorVersion)
endif()
write_basic_package_version_file(${CMAKE_BINARY_DIR}/featbenchConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY ${_compat})
install(FILES ${CMAKE_BINARY_DIR}/featbenchConfig.cmake ${CMAKE_BINARY_DIR}/featbenchConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/featbench_plugin.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/featbench)
