// One evaluation of a flight's right-hand side, sys(state, t, deriv), for each control law on each
// plant, with the system built from a configuration by lib/sim/system_model.hpp (visit_law_system) exactly
// as a flight builds it: the catalog scenario horizontal-random (random initial tilt 16.8 deg,
// body rate and velocity; target (4, 0, 0) m), default gains and vehicle, with controller.law and
//   BM_Rhs/<law>/ideal           controller.plant = ideal (IdealLoop: for double-varp eq. 68)
//   BM_Rhs/<law>/rotors          controller.plant = rotors, default motor lag 0.05 s
//                                (RotorLoop<Law, true>: allocation, clipping, motor rates, eq. 26)
//   BM_Rhs/<law>/rotors-instant  rotors with vehicle.motor_tau = 0 (RotorLoop<Law, false>: the
//                                fixed point h(clip(alloc(tau(h)))) of the rotor momentum)
// for <law> in double-varp, double-varp-damped, so3-varp-full, geometric-se3.
// The inputs are a pool of 1024 states (and times) of the flight's first 10.24 s, recorded by
// Lie-Euler at dt = 0.01 s before the timed loop, taken in turn, so the timing is of a
// representative trajectory rather than of one state; each derivative goes to DoNotOptimize. No
// allocation in the timed loop (the pool is built before it; the systems' operator() is
// allocation-free). Counter: state_dim (dimension of the Euclidean part of the state).
//
// BM_Allocation: eq. (49) with eq. (52) (allocation.hpp allocate_squared: throttle eta, tilt R33,
// body torque), over a pool of 1024 seeded inputs (eta in [0.8, 1.2], R33 in [0.8, 1], torques
// uniform in +-0.05 N m roll/pitch, +-0.01 N m yaw); BM_Allocation/clipped adds clip_speeds to the
// default band [100, 500] rad/s (the square roots and the saturation flags a rotors step needs).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/config.hpp"
#include "varp/sim/law_factories.hpp"
#include "varp/sim/system_model.hpp"
#include "varp/model/allocation.hpp"
#include "varp/integrators/steppers/lie_euler.hpp"
#include "varp/model/random.hpp"

namespace {

using namespace varp;

constexpr std::size_t kPool = 1024;  // power of two: index with a mask
constexpr double kPoolDt = 0.01;  // the step of the flight the pool of states comes from

Config rhs_config(const std::string& law, const std::string& plant, bool motors) {
  Config c;
  apply_scenario(c, "horizontal-random");
  c.controller.law = law;
  c.controller.plant = plant;
  if (!motors) c.vehicle.motor_tau = 0.0;
  return c;
}

/// f(sys, x0) with the concrete loop of cfg's built-in law (each law's field, inlined).
template <class F>
void with_builtin_law(const Config& cfg, F&& f) {
  const std::string& law = cfg.controller.law;
  if (law == "double-varp") visit_law_system(cfg, make_double_varp_law(cfg), f);
  else if (law == "double-varp-damped") visit_law_system(cfg, make_double_varp_damped_law(cfg), f);
  else if (law == "so3-varp-full") visit_law_system(cfg, make_so3_varp_full_law(cfg), f);
  else visit_law_system(cfg, make_geometric_se3_law(cfg), f);
}

void run_rhs(benchmark::State& state, const std::string& law, const std::string& plant, bool motors) {
  const Config cfg = rhs_config(law, plant, motors);
  with_builtin_law(cfg, [&](auto& sys, const auto& x0) {
    using Sys = std::decay_t<decltype(sys)>;
    std::vector<typename Sys::state_type> xs;
    std::vector<double> ts;
    xs.reserve(kPool);
    ts.reserve(kPool);
    auto x = x0;
    double t = 0.0;
    LieEuler st;
    for (std::size_t k = 0; k < kPool; ++k) {
      xs.push_back(x);
      ts.push_back(t);
      st.do_step(sys, x, t, kPoolDt);
      t += kPoolDt;
      sys.after_step(t, x);
    }
    if (!x.x.allFinite() || !x.R.allFinite()) {
      state.SkipWithError("the recorded trajectory left the finite states");
      return;
    }
    typename Sys::deriv_type d;
    std::size_t i = 0;
    for (auto _ : state) {
      const std::size_t k = i++ & (kPool - 1);
      sys(xs[k], ts[k], d);
      benchmark::DoNotOptimize(d);
    }
    state.counters["state_dim"] = static_cast<double>(Sys::N);
  });
}

const char* const kLaws[] = {"double-varp", "double-varp-damped", "so3-varp-full", "geometric-se3"};

[[maybe_unused]] const bool kRegistered = [] {
  for (const char* law : kLaws) {
    const std::string l = law;
    benchmark::RegisterBenchmark(("BM_Rhs/" + l + "/ideal").c_str(),
                                 [l](benchmark::State& s) { run_rhs(s, l, "ideal", true); });
    benchmark::RegisterBenchmark(("BM_Rhs/" + l + "/rotors").c_str(),
                                 [l](benchmark::State& s) { run_rhs(s, l, "rotors", true); });
    benchmark::RegisterBenchmark(("BM_Rhs/" + l + "/rotors-instant").c_str(),
                                 [l](benchmark::State& s) { run_rhs(s, l, "rotors", false); });
  }
  return true;
}();

struct AllocInput {
  Vec3 tau;
  double eta, R33;
};

std::vector<AllocInput> alloc_pool() {
  Rng rng(49);
  std::vector<AllocInput> pool;
  pool.reserve(kPool);
  for (std::size_t k = 0; k < kPool; ++k)
    pool.push_back({Vec3(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.01, 0.01)),
                    rng.uniform(0.8, 1.2), rng.uniform(0.8, 1.0)});
  return pool;
}

void BM_Allocation(benchmark::State& state) {
  const VehicleParams p;
  const std::vector<AllocInput> pool = alloc_pool();
  std::size_t i = 0;
  for (auto _ : state) {
    const AllocInput& in = pool[i++ & (kPool - 1)];
    Vec4 w2 = allocate_squared(p, in.tau, in.eta, in.R33);
    benchmark::DoNotOptimize(w2);
  }
}
BENCHMARK(BM_Allocation);

void BM_Allocation_clipped(benchmark::State& state) {
  const VehicleParams p;
  const std::vector<AllocInput> pool = alloc_pool();
  std::size_t i = 0;
  bool sat[4];
  for (auto _ : state) {
    const AllocInput& in = pool[i++ & (kPool - 1)];
    Vec4 w = clip_speeds(allocate_squared(p, in.tau, in.eta, in.R33), p.w_min, p.w_max, sat);
    benchmark::DoNotOptimize(w);
    benchmark::DoNotOptimize(sat);
  }
}
BENCHMARK(BM_Allocation_clipped)->Name("BM_Allocation/clipped");

}  // namespace
