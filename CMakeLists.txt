cmake_minimum_required(VERSION 3.20)
project(quadcage VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
find_program(QC_CCACHE ccache)
if(QC_CCACHE)
  # Precompiled headers (cmake/pch) need these sloppiness settings to be cacheable; base_dir lets
  # worktrees of the same repository share cache entries.
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      CCACHE_BASEDIR=${CMAKE_CURRENT_SOURCE_DIR} ${QC_CCACHE})
endif()
list(PREPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(QC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QC_BUILD_BENCHMARKS "Build the Google Benchmark executables in bench/ (when the library is found)" ON)
option(QC_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(QC_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang; implies sanitizers)" OFF)
set(QC_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder with meshes/ and osd-shapes/ used by tests and benchmarks (skipped when absent)")

find_package(OpenMesh CONFIG REQUIRED)          # no version file on Debian: give no version
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(OpenSubdiv 3.5 MODULE REQUIRED)    # cmake/FindOpenSubdiv.cmake (Debian's config is broken)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)    # JSON reports (--report, --json)

add_compile_definitions(_USE_MATH_DEFINES QC_VERSION="${PROJECT_VERSION}")
set(QC_WARNINGS -Wall -Wextra)
if(QC_SANITIZE OR QC_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(QC_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_subdirectory(core)
add_subdirectory(remesh)
add_subdirectory(subdiv)
add_subdirectory(fit)
add_subdirectory(export)
add_subdirectory(tools)
if(QC_BUILD_TESTS OR QC_BUILD_BENCHMARKS)
  add_subdirectory(testing)   # generated meshes for tests and benchmarks, not installed
endif()
if(QC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
# Python module: on by default when pybind11 and the Python headers are found.
# Debian's interpreter has python3-numpy; a pyenv python3 earlier on PATH has not: prefer Debian's.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development QUIET)
find_package(pybind11 CONFIG QUIET)
option(QC_PYTHON "Build the quadcage Python module (pybind11)" ${pybind11_FOUND})
if(QC_PYTHON AND pybind11_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)
endif()
add_subdirectory(blender)   # the Blender add-on's zip (with the module when built) and its test
find_package(benchmark QUIET)
if(benchmark_FOUND AND QC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(QC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# quadcage::quadcage: every library of the toolkit in one link item (downstream convenience).
add_library(quadcage_all INTERFACE)
target_link_libraries(quadcage_all INTERFACE quadcage_export quadcage_fit quadcage_subdiv quadcage_remesh quadcage_core)
set_target_properties(quadcage_all PROPERTIES EXPORT_NAME quadcage)
add_library(quadcage::quadcage ALIAS quadcage_all)

# ---- Installation: headers, libraries, quadcageConfig.cmake (find_package(quadcage)) ----
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS quadcage_core quadcage_remesh quadcage_subdiv quadcage_fit quadcage_export quadcage_all EXPORT quadcageTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS quadcage RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir core remesh subdiv fit export)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/quadcage/${dir} FILES_MATCHING PATTERN "*.h")
endforeach()
install(DIRECTORY include/quadcage/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/quadcage FILES_MATCHING PATTERN "*.h")
install(FILES cmake/FindOpenSubdiv.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadcage)
install(EXPORT quadcageTargets NAMESPACE quadcage:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadcage)
configure_package_config_file(cmake/quadcageConfig.cmake.in ${CMAKE_BINARY_DIR}/quadcageConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadcage)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/quadcageConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/quadcageConfig.cmake ${CMAKE_BINARY_DIR}/quadcageConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/quadcage)
