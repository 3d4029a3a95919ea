# quadcage_testing: generated meshes and cages for the tests and benchmarks (analytic shapes with
# known curvature and directions, hand-built subdivision cages). Not installed.
file(GLOB QC_TESTING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(quadcage_testing STATIC ${QC_TESTING_SOURCES})
target_link_libraries(quadcage_testing PUBLIC quadcage_core)
target_compile_options(quadcage_testing PRIVATE ${QC_WARNINGS})
target_precompile_headers(quadcage_testing PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/qc_pch.h)
