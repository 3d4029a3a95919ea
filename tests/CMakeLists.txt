# One GoogleTest executable per test file (stem = the stage's stem). Tests that need the shared
# meshes read QC_TEST_DATA (env var overrides the configured default) and GTEST_SKIP when absent.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(qc_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
target_include_directories(qc_test_support PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qc_test_support PUBLIC quadcage_export quadcage_subdiv quadcage_remesh GTest::gtest GTest::gmock ${QC_STB_LIBRARY})
target_compile_definitions(qc_test_support PUBLIC
  QC_TEST_DATA_DEFAULT="${QC_TEST_DATA}"
  QC_CLI_PATH="$<TARGET_FILE:quadcage>"
  QC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Two test executables, not one per file: each test file (stem = the stage's stem) is one source
# of qc_unit_tests (tests/*_test.cpp, label "unit") or qc_e2e_tests (tests/e2e/*_test.cpp, label
# "e2e", ctest names prefixed "e2e."). One executable per file meant 37 links against every
# library and 37 parses of GoogleTest/OpenMesh; with a shared precompiled header the cold CI
# build on 2 cores is much shorter (README, "Build time"). Run one file's tests with
# --gtest_filter or ctest -R.
file(GLOB QC_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(qc_unit_tests ${QC_UNIT_TESTS})
target_link_libraries(qc_unit_tests PRIVATE qc_test_support GTest::gtest_main util)  # util: forkpty (progress_bar_test)
# Test code itself at -O1: it is mostly GoogleTest macros, and -O3 on it doubled the compile time
# of the suite; the libraries under test keep the project's build type.
target_compile_options(qc_unit_tests PRIVATE ${QC_WARNINGS} -O1 -Wno-maybe-uninitialized)  # OpenMesh headers at -O1
target_precompile_headers(qc_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/qc_test_pch.h)
add_dependencies(qc_unit_tests quadcage)
gtest_discover_tests(qc_unit_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS unit TIMEOUT 300)

file(GLOB QC_E2E_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*_test.cpp)
# The robustness tests take minutes (every shared mesh, the bad-input corpus): their own executable
# with a high COST, so that ctest -j starts them first on a fresh tree (no cost data yet) instead
# of leaving them as a serial tail.
list(REMOVE_ITEM QC_E2E_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/robustness_test.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/e2e/blender_import_test.cpp)
add_executable(qc_e2e_tests ${QC_E2E_TESTS})
target_link_libraries(qc_e2e_tests PRIVATE qc_test_support GTest::gtest_main)
target_compile_options(qc_e2e_tests PRIVATE ${QC_WARNINGS} -O1 -Wno-maybe-uninitialized)
target_precompile_headers(qc_e2e_tests REUSE_FROM qc_unit_tests)
add_dependencies(qc_e2e_tests quadcage)
gtest_discover_tests(qc_e2e_tests TEST_PREFIX "e2e." DISCOVERY_TIMEOUT 120 PROPERTIES LABELS e2e TIMEOUT 900)

# Blender import (issue 8): label "blender" (ctest -L blender; one label: gtest_discover_tests
# flattens a list), skipped with a message when blender is not on PATH.
add_executable(qc_blender_tests ${CMAKE_CURRENT_SOURCE_DIR}/e2e/blender_import_test.cpp)
target_link_libraries(qc_blender_tests PRIVATE qc_test_support GTest::gtest_main)
target_compile_options(qc_blender_tests PRIVATE ${QC_WARNINGS} -O1 -Wno-maybe-uninitialized)
target_precompile_headers(qc_blender_tests REUSE_FROM qc_unit_tests)
add_dependencies(qc_blender_tests quadcage)
gtest_discover_tests(qc_blender_tests TEST_PREFIX "e2e." DISCOVERY_TIMEOUT 120
                     PROPERTIES LABELS blender TIMEOUT 900)

add_executable(qc_robustness_tests ${CMAKE_CURRENT_SOURCE_DIR}/e2e/robustness_test.cpp)
target_link_libraries(qc_robustness_tests PRIVATE qc_test_support GTest::gtest_main)
target_compile_options(qc_robustness_tests PRIVATE ${QC_WARNINGS} -O1 -Wno-maybe-uninitialized)
target_precompile_headers(qc_robustness_tests REUSE_FROM qc_unit_tests)
add_dependencies(qc_robustness_tests quadcage)
gtest_discover_tests(qc_robustness_tests TEST_PREFIX "e2e." DISCOVERY_TIMEOUT 120
                     PROPERTIES LABELS e2e TIMEOUT 900 COST 10000)

# find_package(quadcage) from an installed tree (issue 10).
add_test(NAME downstream_find_package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(downstream_find_package PROPERTIES LABELS "package" TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "downstream all ok")
