// One step of each higher-order Lie-group scheme on the double-VARP closed loop, with exactly the
// setup of bench_step.cpp (eq. 68, tau2 world frame, default gains, fixed target 4 m away, no
// impulses, initial yaw 0.3 rad and body rate (0.2, -0.1, 0.3), state reset every 1000 steps of
// 0.01 s), so that the times compare directly with BM_Step/lie-euler there:
//   BM_Step/rkmk2   Rkmk2::do_step  (2 field evaluations, 2 Exp, 1 dexp^-1)
//   BM_Step/cg3     Cg3::do_step    (3 field evaluations, 6 Exp)
//   BM_Step/rkmk4   Rkmk4::do_step  (4 field evaluations, 4 Exp, 3 dexp^-1)
//   BM_Step/rkmk45  one accepted Rkmk45::try_step with its FSAL value (6 new evaluations)
//   BM_DexpInvStep  Rkmk4::do_step on a constant field (the cost of the Lie-group machinery of a
//                   step alone: 4 Exp, 3 dexp^-1, the stage combinations and the event look-up)
#include <benchmark/benchmark.h>

#include "varp/loops/double_varp_loop.hpp"
#include "varp/integrators/steppers/cg3.hpp"
#include "varp/integrators/options.hpp"
#include "varp/integrators/steppers/rkmk.hpp"
#include "varp/integrators/steppers/dormand_prince.hpp"
#include "varp/integrators/integrate_adaptive.hpp"
#include "varp/lie/so3.hpp"

namespace {

using namespace varp;

constexpr double kDt = 0.01;
constexpr int kResetEvery = 1000;

DoubleVarpLoop make_loop() {
  DoubleVarpLoop sys;
  sys.targets.points = {Vec3(4.0, 0.0, 0.0)};
  return sys;
}

State initial_state() {
  State s;
  s.R = so3::Exp(0.3 * Vec3::UnitZ());
  W(s) = Vec3(0.2, -0.1, 0.3);
  return s;
}

template <class Stepper>
void run_stepper(benchmark::State& state) {
  const DoubleVarpLoop sys = make_loop();
  const State s0 = initial_state();
  State s = s0;
  Stepper st;
  int k = 0;
  double t = 0.0;
  for (auto _ : state) {
    st.do_step(sys, s, t, kDt);
    benchmark::DoNotOptimize(s);
    t += kDt;
    if (++k == kResetEvery) {
      s = s0;
      k = 0;
      t = 0.0;
    }
  }
}

void BM_Step_rkmk2(benchmark::State& state) { run_stepper<Rkmk2>(state); }
BENCHMARK(BM_Step_rkmk2)->Name("BM_Step/rkmk2");

void BM_Step_cg3(benchmark::State& state) { run_stepper<Cg3>(state); }
BENCHMARK(BM_Step_cg3)->Name("BM_Step/cg3");

void BM_Step_rkmk4(benchmark::State& state) { run_stepper<Rkmk4>(state); }
BENCHMARK(BM_Step_rkmk4)->Name("BM_Step/rkmk4");

/// An accepted adaptive step at h = kDt (the FSAL value carried over, as in integrate_adaptive).
void BM_Step_rkmk45(benchmark::State& state) {
  const DoubleVarpLoop sys = make_loop();
  const State s0 = initial_state();
  State s = s0, s1;
  StateDot f0, f1;
  sys(s, 0.0, f0);
  IntegratorOptions o;
  o.rtol = o.atol = 1e-6;
  const Rkmk45 st;
  int k = 0;
  double t = 0.0;
  for (auto _ : state) {
    const double err = st.try_step(sys, s, f0, t, kDt, sys.next_event(t), o, s1, f1);
    benchmark::DoNotOptimize(err);
    s = s1;
    f0 = f1;
    t += kDt;
    if (++k == kResetEvery) {
      s = s0;
      sys(s, 0.0, f0);
      k = 0;
      t = 0.0;
    }
  }
}
BENCHMARK(BM_Step_rkmk45)->Name("BM_Step/rkmk45");

/// A field that costs nothing: xi constant (~1 rad/s), xdot = 0.
struct ConstantField {
  using state_type = LieState<3>;
  using deriv_type = LieTangent<3>;
  Vec3 w = Vec3(0.6, -0.5, 0.7);
  void operator()(const state_type& s, double, deriv_type& d) const {
    d.xi = w + 0.1 * s.x;
    d.x.setZero();
  }
};

void BM_DexpInvStep(benchmark::State& state) {
  const ConstantField sys;
  LieState<3> s;
  Rkmk4 st;
  double t = 0.0;
  for (auto _ : state) {
    st.do_step(sys, s, t, kDt);
    benchmark::DoNotOptimize(s);
    t += kDt;
  }
}
BENCHMARK(BM_DexpInvStep);

}  // namespace
