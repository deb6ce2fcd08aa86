# varp_bench: Google Benchmark suite, BM_<Thing>/<variant> mirroring the tests.
file(GLOB VARP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT VARP_BENCH_SOURCES)
  return()
endif()
add_executable(varp_bench ${VARP_BENCH_SOURCES})
target_link_libraries(varp_bench PRIVATE varp_cli benchmark::benchmark benchmark::benchmark_main
                      varp_warnings)
varp_precompile(varp_bench <benchmark/benchmark.h>)
set_target_properties(varp_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Two translation units instead of seven (the benchmarks share gbenchmark's, Eigen's and the
# loops' instantiations): those of whole flights and studies, and those of steps and kernels.
varp_unity_group(varp_bench bench_flights bench_flight.cpp bench_montecarlo.cpp bench_optimize.cpp)
varp_unity_group(varp_bench bench_kernels bench_rhs.cpp bench_so3.cpp bench_step.cpp)
