# One GoogleTest executable per test file (stem = the stage's stem). Tests that need the shared
# meshes read QC_TEST_DATA (env var overrides the configured default) and GTEST_SKIP when absent.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(qc_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
target_include_directories(qc_test_support PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qc_test_support PUBLIC quadcage_export quadcage_subdiv quadcage_remesh quadcage_testing GTest::gtest GTest::gmock ${QC_STB_LIBRARY})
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
# qc_test_executable(NAME SOURCES... PREFIX p LABEL l TIMEOUT s [COST c] [PCH header | PCH_FROM target])
# One GoogleTest executable, discovered into ctest tests named PREFIX + Suite.Test. Test code is
# compiled at -O1 (mostly GoogleTest macros; -O3 on it doubled the suite's compile time; the
# libraries under test keep the project's build type); -Wno-maybe-uninitialized silences OpenMesh
# headers at -O1. LABEL is a single label (gtest_discover_tests flattens lists).
function(qc_test_executable name)
  cmake_parse_arguments(T "" "PREFIX;LABEL;TIMEOUT;COST;PCH;PCH_FROM" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE qc_test_support GTest::gtest_main ${T_LIBS})
  target_compile_options(${name} PRIVATE ${QC_WARNINGS} -O1 -Wno-maybe-uninitialized)
  if(T_PCH)
    target_precompile_headers(${name} PRIVATE ${T_PCH})
  else()
    target_precompile_headers(${name} REUSE_FROM ${T_PCH_FROM})
  endif()
  add_dependencies(${name} quadcage)
  set(props LABELS ${T_LABEL} TIMEOUT ${T_TIMEOUT})
  if(T_COST)
    list(APPEND props COST ${T_COST})
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${T_PREFIX}" DISCOVERY_TIMEOUT 120 PROPERTIES ${props})
endfunction()

file(GLOB QC_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
qc_test_executable(qc_unit_tests SOURCES ${QC_UNIT_TESTS} LIBS util  # util: forkpty (progress_bar_test)
                   LABEL unit TIMEOUT 300 PCH ${PROJECT_SOURCE_DIR}/cmake/pch/qc_test_pch.h)

file(GLOB QC_E2E_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*_test.cpp)
list(REMOVE_ITEM QC_E2E_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/robustness_test.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/e2e/blender_import_test.cpp)
qc_test_executable(qc_e2e_tests SOURCES ${QC_E2E_TESTS} PREFIX "e2e." LABEL e2e TIMEOUT 900 PCH_FROM qc_unit_tests)
# Blender import: label "blender" (ctest -L blender), skipped with a message when
# blender is not on PATH.
qc_test_executable(qc_blender_tests SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/e2e/blender_import_test.cpp PREFIX "e2e."
                   LABEL blender TIMEOUT 900 PCH_FROM qc_unit_tests)
# The robustness tests take minutes (every shared mesh, the bad-input corpus): their own executable
# with a high COST, so that ctest -j starts them first on a fresh tree (no cost data yet) instead
# of leaving them as a serial tail.
qc_test_executable(qc_robustness_tests SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/e2e/robustness_test.cpp PREFIX "e2e."
                   LABEL e2e TIMEOUT 900 COST 10000 PCH_FROM qc_unit_tests)

# find_package(quadcage) from an installed tree.
add_test(NAME downstream_find_package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(downstream_find_package PROPERTIES LABELS "package" TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "downstream all ok")

# Source checks (label "lint"): no function over 150 lines outside tests, no development history
# in source comments or doc headings, libraries include only the layers below them.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME lint_function_length
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/long_functions.py --max 150
                   ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/remesh ${PROJECT_SOURCE_DIR}/subdiv
                   ${PROJECT_SOURCE_DIR}/export ${PROJECT_SOURCE_DIR}/fit ${PROJECT_SOURCE_DIR}/tools ${PROJECT_SOURCE_DIR}/python
                   ${PROJECT_SOURCE_DIR}/testing)
  add_test(NAME lint_history COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/lint_history.py ${PROJECT_SOURCE_DIR})
  add_test(NAME lint_layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/lint_layers.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(lint_function_length lint_history lint_layers PROPERTIES LABELS lint TIMEOUT 60)
endif()
