// A user's program: register a control law of its own (pd_law.hpp) and run three studies on it
// through varp's C++ API -- the hover linearisation, a convergence study of two schemes and a
// small Monte Carlo -- next to the paper's law for comparison. Prints one line per number:
//   <law> <quantity> <value>
// with every digit, so that a test can compare the paper's law's lines with `varp`'s own outputs.
#include <cstdio>
#include <string>

#include "pd_law.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/converge/converge.hpp"
#include "varp/studies/montecarlo/montecarlo.hpp"
#include "varp/studies/stability/stability.hpp"

namespace {

void print(const std::string& law, const std::string& what, double x) {
  std::printf("%s %s %.17g\n", law.c_str(), what.c_str(), x);
}

/// The catalog's horizontal flight (4 m at the same height) flown by `law`.
varp::Config horizontal(const std::string& law) {
  varp::Config c;
  varp::apply_scenario(c, "horizontal");
  c.controller.law = law;
  varp::validate(c);
  return c;
}

void hover_stability(const std::string& law) {
  varp::studies::StabilityOptions o;
  o.analyses = {varp::studies::StabilityAnalysis::hover};
  o.variants = {{law, law, varp::Tau2Frame::world, false}};  // the law as configured
  const varp::studies::HoverResult r = varp::studies::hover_analysis(o, horizontal(law));
  print(law, "hover_abscissa", r.variants.front().spectrum.abscissa);
}

void convergence(const std::string& law) {
  varp::Config c = horizontal(law);
  c.sim.tf = 4.0;
  varp::studies::ConvergeOptions o;
  o.problem = "flight";
  o.schemes = {"lie-euler", "rkmk4"};
  o.dts = {0.02, 0.01, 0.005, 0.0025};
  o.repeats = 1;
  varp::engine::Context ctx(1);
  const varp::studies::ConvergeResult r = varp::studies::run_converge(o, c, ctx);
  for (const auto& s : r.orders)
    if (s.estimate.fit) print(law, "order_" + s.scheme, s.estimate.fit->slope);
}

void monte_carlo(const std::string& law) {
  varp::Config c = horizontal(law);
  c.sim.tf = 30.0;
  varp::studies::MonteCarloOptions o;
  o.samples = 8;
  o.seed = 1;
  varp::engine::Context ctx(2);
  const varp::studies::MonteCarloResult r = varp::studies::run_montecarlo(o, c, ctx);
  print(law, "montecarlo_success_rate", r.rate);
  print(law, "montecarlo_median_peak_effort", *r.distributions.at("peak_effort").median);
}

}  // namespace

int main() {
  register_pd_law();  // now controller.law = "pd-so3" works like a built-in law
  for (const std::string law : {"pd-so3", "double-varp"}) {
    hover_stability(law);
    convergence(law);
    monte_carlo(law);
  }
  return 0;
}
