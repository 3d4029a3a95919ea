# quadcage_fit: limit-surface fitting of cages to a reference mesh and limit-surface deviation
# (the level-K limit of subdiv/ against M through core/surface_index.h and core/metrics.h).
file(GLOB QC_FIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(quadcage_fit STATIC ${QC_FIT_SOURCES})
target_link_libraries(quadcage_fit PUBLIC quadcage_subdiv quadcage_core nlohmann_json::nlohmann_json)
target_compile_options(quadcage_fit PRIVATE ${QC_WARNINGS})
target_precompile_headers(quadcage_fit PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/qc_pch.h)
set_target_properties(quadcage_fit PROPERTIES EXPORT_NAME fit)
add_library(quadcage::fit ALIAS quadcage_fit)
set_target_properties(quadcage_fit PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module too
