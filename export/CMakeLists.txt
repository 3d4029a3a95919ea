# quadcage_export (namespace qc::gltf): tessellation of limit surfaces, glTF writer and reader.
file(GLOB QC_EXPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(quadcage_export STATIC ${QC_EXPORT_SOURCES})
target_link_libraries(quadcage_export PUBLIC quadcage_subdiv quadcage_core TinyGLTF::TinyGLTF)
target_compile_options(quadcage_export PRIVATE ${QC_WARNINGS})
target_precompile_headers(quadcage_export PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/qc_pch.h)
set_target_properties(quadcage_export PROPERTIES EXPORT_NAME export)
add_library(quadcage::export ALIAS quadcage_export)
