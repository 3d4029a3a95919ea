# quadcage_remesh: the remeshing stages (features, curvature, cross field, isotropic remeshing,
# local updates, projection, spatial order, alignment, quad extraction), the post-processing
# phases in post/ and the pipeline that orders them. Sources are globbed so that adding a stage
# needs no edit here (one stage = one .h/.cpp pair).
file(GLOB QC_REMESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/post/*.cpp)
add_library(quadcage_remesh STATIC ${QC_REMESH_SOURCES})
target_link_libraries(quadcage_remesh PUBLIC quadcage_core quadcage_fit nlohmann_json::nlohmann_json)
target_compile_options(quadcage_remesh PRIVATE ${QC_WARNINGS})
target_precompile_headers(quadcage_remesh PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/qc_pch.h)
set_target_properties(quadcage_remesh PROPERTIES EXPORT_NAME remesh)
add_library(quadcage::remesh ALIAS quadcage_remesh)
