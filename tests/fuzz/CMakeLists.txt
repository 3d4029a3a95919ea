# libFuzzer targets for the readers (issue 9). Configure a separate tree with clang:
#   CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DQC_FUZZ=ON -DQC_BUILD_TESTS=OFF
#   cmake --build build-fuzz --target fuzz_read_obj ... ; build-fuzz/bin/fuzz_read_obj -max_total_time=60 CORPUS
file(GLOB QC_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_read_*.cpp)
foreach(src ${QC_FUZZERS})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE quadcage_remesh)
  target_link_options(${stem} PRIVATE -fsanitize=fuzzer)
endforeach()
