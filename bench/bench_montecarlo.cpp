// Monte Carlo throughput: one iteration is one flight of the `varp montecarlo` base configuration
// (the defaults: 60 s at the catalog's default step sim.dt = 0.01 s with lie-euler, random initial
// conditions, flight i with sim.seed = derive_seed(1, i)), run_flight without a trajectory sink,
// as the study does.
//   BM_MonteCarlo/threads:1   one thread
//   BM_MonteCarlo/threads:2   two threads flying different flights concurrently
// Counter flights_per_second: flights per wall-clock second, summed over the threads (the
// throughput a study gets on that many cores; compare with `time varp montecarlo --jobs N`).
#include <benchmark/benchmark.h>

#include <chrono>

#include "varp/sim/config.hpp"
#include "varp/sim/flight.hpp"
#include "varp/model/random.hpp"

namespace {

using namespace varp;

void BM_MonteCarlo(benchmark::State& state) {
  Config base;
  base.init.random = true;
  std::uint64_t i = static_cast<std::uint64_t>(state.thread_index());
  const auto step = static_cast<std::uint64_t>(state.threads());
  double flights = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    Config c = base;
    c.sim.seed = derive_seed(1, i);
    i += step;
    const Summary s = run_flight(c);
    benchmark::DoNotOptimize(s.final_distance);
    flights += 1.0;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.counters["flights_per_second"] = benchmark::Counter(wall > 0.0 ? flights / wall : 0.0);
}
BENCHMARK(BM_MonteCarlo)->Threads(1)->Threads(2)->Unit(benchmark::kMillisecond);

}  // namespace
