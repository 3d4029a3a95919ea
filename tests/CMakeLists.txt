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

file(GLOB QC_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${QC_UNIT_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE qc_test_support GTest::gtest_main)
  target_compile_options(${stem} PRIVATE ${QC_WARNINGS})
  add_dependencies(${stem} quadcage)
  gtest_discover_tests(${stem} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 300)
endforeach()

# End-to-end tests on ../shared meshes: labelled "e2e" (and "slow" by their own choice).
file(GLOB QC_E2E_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*_test.cpp)
foreach(src ${QC_E2E_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(e2e_${stem} ${src})
  target_link_libraries(e2e_${stem} PRIVATE qc_test_support GTest::gtest_main)
  target_compile_options(e2e_${stem} PRIVATE ${QC_WARNINGS})
  add_dependencies(e2e_${stem} quadcage)
  gtest_discover_tests(e2e_${stem} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS e2e TIMEOUT 900)
endforeach()

# find_package(quadcage) from an installed tree (issue 10).
add_test(NAME downstream_find_package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(downstream_find_package PROPERTIES LABELS "package" TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "downstream ok: 6 feature edges, 4 corners")
