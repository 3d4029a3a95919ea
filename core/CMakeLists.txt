# quadcage_core: the foundation every stage stands on. Mesh types and the persistent property
# names, RawMesh, errors, io, repair, load, atomic files, progress, the thread pool, geometry
# helpers, the BVH (SurfaceIndex) and the local walk over M, quality metrics. OpenMesh and Eigen
# only; nothing here knows a remeshing or subdivision stage.
file(GLOB QC_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(quadcage_core STATIC ${QC_CORE_SOURCES})
target_include_directories(quadcage_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(quadcage_core PUBLIC OpenMeshCore Eigen3::Eigen Threads::Threads)
target_compile_options(quadcage_core PRIVATE ${QC_WARNINGS})
target_precompile_headers(quadcage_core PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/qc_pch.h)
set_target_properties(quadcage_core PROPERTIES EXPORT_NAME core)
target_include_directories(quadcage_core INTERFACE $<INSTALL_INTERFACE:include/quadcage> $<INSTALL_INTERFACE:include>)
add_library(quadcage::core ALIAS quadcage_core)
