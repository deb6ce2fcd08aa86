// Cost of one `varp optimize` evaluation: the four-scenario set above, below, horizontal, vertical
// (catalog configurations, 90 s each at sim.dt = 0.01 s with lie-euler) flown at the default gains,
// one after the other on one thread, as one evaluation of `varp optimize --jobs 1` does.
//   BM_OptimizeEvaluation/ideal    controller.plant = ideal (the paper's closed loop, eq. 68)
//   BM_OptimizeEvaluation/rotors   controller.plant = rotors (allocation, band, motor lag)
// Counter evaluations_per_second: 1 / (time per evaluation); a 1,000-evaluation run takes
// 1000 / that seconds on one core (docs/studies/optimize.md).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/config.hpp"
#include "varp/sim/flight.hpp"

namespace {

using namespace varp;

void BM_OptimizeEvaluation(benchmark::State& state, const std::string& plant) {
  std::vector<Config> set;
  for (const char* name : {"above", "below", "horizontal", "vertical"}) {
    Config c;
    apply_scenario(c, name);
    c.controller.plant = plant;
    set.push_back(c);
  }
  for (auto _ : state) {
    double sum = 0.0;
    for (const Config& c : set) sum += run_flight(c).integrated_effort;
    benchmark::DoNotOptimize(sum);
  }
  state.counters["evaluations_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_OptimizeEvaluation, ideal, std::string("ideal"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeEvaluation, rotors, std::string("rotors"))->Unit(benchmark::kMillisecond);

}  // namespace
