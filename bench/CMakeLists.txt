# varp_bench: Google Benchmark suite, BM_<Thing>/<variant> mirroring the tests.
file(GLOB VARP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT VARP_BENCH_SOURCES)
  return()
endif()
add_executable(varp_bench ${VARP_BENCH_SOURCES})
target_link_libraries(varp_bench PRIVATE varp_cli benchmark::benchmark benchmark::benchmark_main
                      varp_warnings)
set_target_properties(varp_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# One translation unit, without a precompiled header (the benchmarks share gbenchmark's, Eigen's
# and the loops' instantiations; a PCH costs more than it saves for one unit).
varp_unity_group(varp_bench bench ${VARP_BENCH_SOURCES})
