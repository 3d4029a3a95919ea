# libFuzzer targets for the readers. Configure a separate tree with clang:
#   CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DQC_FUZZ=ON -DQC_BUILD_TESTS=OFF
#   cmake --build build-fuzz --target fuzz_read_obj ... ; build-fuzz/bin/fuzz_read_obj -max_total_time=60 CORPUS
# The targets link only the reader and repair sources (qc_fuzz_io), not all of quadcage_remesh,
# so that the sanitizer build in .ci/run (scripts/ci_sanitize.sh) stays short.
set(QC_FUZZ_IO_SOURCES io.cpp io_write.cpp raw_mesh.cpp repair.cpp load.cpp atomic_file.cpp progress.cpp)
list(TRANSFORM QC_FUZZ_IO_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/core/)
add_library(qc_fuzz_io STATIC ${QC_FUZZ_IO_SOURCES})
target_include_directories(qc_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qc_fuzz_io PUBLIC OpenMeshCore Eigen3::Eigen Threads::Threads)
file(GLOB QC_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_read_*.cpp)
foreach(src ${QC_FUZZERS})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE qc_fuzz_io)
  target_link_options(${stem} PRIVATE -fsanitize=fuzzer)
endforeach()
