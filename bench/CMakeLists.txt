# Google Benchmark programs: bench/<name>_bench.cpp becomes bench/<name>_bench. Whole-run
# benchmarks are shell scripts beside them (they time the icedrill binary and peers).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE icedrill_core icedrill_doe icedrill_surrogate
                        icedrill_engine benchmark::benchmark_main icedrill_options)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endforeach()
