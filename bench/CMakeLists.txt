# Benchmarks (never run as tests): one executable per bench/bench_*.cpp, Google Benchmark.
file(GLOB QC_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${QC_BENCHES})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE quadcage_export quadcage_subdiv quadcage_remesh quadcage_testing benchmark::benchmark)
  target_compile_definitions(${stem} PRIVATE QC_TEST_DATA_DEFAULT="${QC_TEST_DATA}")
  target_compile_options(${stem} PRIVATE ${QC_WARNINGS})
endforeach()
