# quadcage_remesh: mesh types, io, repair, BVH, field, remeshing stages, metrics, pipeline.
# Sources are globbed so that adding a stage needs no edit here (one stage = one .h/.cpp pair).
file(GLOB QC_REMESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(quadcage_remesh STATIC ${QC_REMESH_SOURCES})
target_include_directories(quadcage_remesh PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(quadcage_remesh PUBLIC OpenMeshCore OpenMeshTools Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
target_compile_options(quadcage_remesh PRIVATE ${QC_WARNINGS})
target_precompile_headers(quadcage_remesh PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/qc_pch.h)
set_target_properties(quadcage_remesh PROPERTIES EXPORT_NAME remesh)
target_include_directories(quadcage_remesh INTERFACE $<INSTALL_INTERFACE:include/quadcage> $<INSTALL_INTERFACE:include>)
add_library(quadcage::remesh ALIAS quadcage_remesh)
