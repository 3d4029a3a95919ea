# quadcage_subdiv: cage tags, T-vertex splitting, Catmull-Clark, limit evaluation, OpenSubdiv bridge.
file(GLOB QC_SUBDIV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(quadcage_subdiv STATIC ${QC_SUBDIV_SOURCES})
target_link_libraries(quadcage_subdiv PUBLIC quadcage_core OpenSubdiv::osdCPU)
target_compile_options(quadcage_subdiv PRIVATE ${QC_WARNINGS})
target_precompile_headers(quadcage_subdiv PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/qc_pch.h)
set_target_properties(quadcage_subdiv PROPERTIES EXPORT_NAME subdiv)
add_library(quadcage::subdiv ALIAS quadcage_subdiv)
