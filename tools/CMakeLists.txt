# The quadcage executable: main.cpp dispatches to one cmd_*.cpp per subcommand; each registers
# itself with the command registry (tools/cli.h), so adding a subcommand needs no edit here.
file(GLOB QC_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(quadcage ${QC_TOOL_SOURCES})
target_link_libraries(quadcage PRIVATE quadcage_export quadcage_subdiv quadcage_remesh)
target_compile_options(quadcage PRIVATE ${QC_WARNINGS})
target_precompile_headers(quadcage PRIVATE ${PROJECT_SOURCE_DIR}/cmake/pch/qc_pch.h)
find_library(QC_STB_LIBRARY stb REQUIRED)   # Debian libstb-dev: compiled stb (PNG writer for render)
target_link_libraries(quadcage PRIVATE ${QC_STB_LIBRARY})
