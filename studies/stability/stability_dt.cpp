// The step analysis of the stability study (stability.hpp): the largest stable step of every
// fixed-step scheme, bracketed by doubling (or halving) then bisection on a pass/fail criterion
// against a fine reference flight, and beside it the linear prediction of step_map.hpp.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "varp/integrators/scheme_info.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/studies/stability/stability.hpp"
#include "varp/studies/stability/step_map.hpp"

namespace varp::studies {

namespace {

/// Keeps the position of the last recorded row: the final state of a flight (or where it stopped).
class LastPosition final : public TrajectorySink {
 public:
  void row(const FlightSample& s) override { q_final = q(s.x); }
  Vec3 q_final = Vec3::Zero();
};

/// Text for a CSV cell: no separators or line breaks.
std::string csv_text(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '\n' || c == '\r') c = ';';
  return s;
}

/// Record trial t at dt as the new stable (pass) or unstable (fail) end of b.
void record(StepBracket& b, double dt, const StepTrial& t) {
  if (t.pass) {
    b.stable = dt;
    b.at_stable = t;
  } else {
    b.unstable = dt;
    b.at_unstable = t;
  }
}

}  // namespace

StepBracket bracket_max_dt(const StepSearch& s, const std::function<StepTrial(double)>& trial) {
  StepBracket b;
  const auto try_step = [&](double dt) {
    ++b.trials;
    const StepTrial t = trial(dt);
    record(b, dt, t);
    return t.pass;
  };
  if (try_step(s.dt0)) {
    while (*b.stable < s.cap && try_step(std::min(2.0 * *b.stable, s.cap))) {
    }
  } else {
    double d = s.dt0;
    for (int k = 0; k < s.max_halvings && !b.stable; ++k) try_step(d *= 0.5);
  }
  if (b.stable && b.unstable)
    while (*b.unstable - *b.stable > s.rel * *b.stable) try_step(0.5 * (*b.stable + *b.unstable));
  return b;
}

DtReference dt_reference(const StabilityOptions& o, const Config& base) {
  DtReference ref;
  ref.base = base;
  if (!(ref.base.disturbance.duration > 0.0)) ref.base.disturbance.duration = base.sim.dt;
  Config rc = ref.base;
  rc.sim.integrator = o.ref_scheme;
  rc.sim.dt = ref.dt = ref.base.sim.dt / o.ref_divisor;
  LastPosition last;
  const Summary s = run_flight(rc, &last);
  if (!succeeded(s, Success::met_target))
    throw std::runtime_error("dt: the reference flight (" + o.ref_scheme + " at dt = " +
                             format_number(rc.sim.dt) + " s) does not settle (status " + to_string(s.status) +
                             "): the step criterion needs a configuration whose flight settles");
  ref.q_final = last.q_final;
  return ref;
}

std::string dt_criterion(const StabilityOptions& o, const DtReference& ref) {
  return "status ok and settled within sim.arrive_tol and |q(tf) - q_ref(tf)| <= " + format_number(o.dt_tol) +
         " m; q_ref: " + o.ref_scheme + " at dt = " + format_number(ref.dt) + " s";
}

StepTrial dt_trial(const DtReference& ref, const std::string& scheme, double dt, double tol) {
  Config c = ref.base;
  c.sim.integrator = scheme;
  c.sim.dt = dt;
  LastPosition last;
  const Summary s = run_flight(c, &last);
  StepTrial t;
  t.deviation = (last.q_final - ref.q_final).norm();
  if (s.status != FlightStatus::ok)
    t.why = std::string(to_string(s.status)) + " at t = " + text_number(s.t_end) + " s";
  else if (!s.time_to_target)
    t.why = "not settled (final distance " + text_number(s.final_distance) + " m)";
  else if (!(t.deviation <= tol))
    t.why = "final position " + text_number(t.deviation) + " m from the reference";
  t.pass = t.why.empty();
  return t;
}

namespace {

/// Why the linear prediction and the flight limit of r differ by more than kPredictionAgreement,
/// or "" where they agree (or one of them is missing; a flight limit at the cap counts as one). The
/// bisection judges a whole flight (settled, final position within dt_tol of the reference), the
/// prediction only the linearisation at hover.
std::string disagreement(const MaxDtRow& r) {
  if (!r.predicted || !r.stable) return "";
  const double rel = *r.predicted / *r.stable - 1.0;
  if (std::fabs(rel) <= kPredictionAgreement) return "";
  const std::string by = text_number(100.0 * rel, 3) + " % from dt_stable: ";
  if (rel > 0.0)
    return by + "the flight fails below the linear limit (" + r.failure_unstable +
           "): the transient far from hover (nonlinear) or the accuracy bound dt_tol sets the flight's limit";
  return by + "the flight passes above the linear limit: the unstable hover mode does not grow past the "
              "criterion within sim.tf";
}

/// The prediction of `scheme` at the hover point of ref.base, searched like the bisection.
void add_prediction(MaxDtRow& r, const StepSearch& s, const DtReference& ref) {
  const StepPrediction p = predict_hover_max_dt(ref.base, r.scheme, s);
  r.predicted = p.max_dt();
  if (r.predicted) r.predicted_rho = p.rho_stable;
  r.predicted_note = csv_text(p.note.empty() ? disagreement(r) : p.note);
}

MaxDtRow max_dt_row(const StabilityOptions& o, const DtReference& ref, const std::string& scheme) {
  MaxDtRow r;
  r.scheme = scheme;
  if (scheme_info(scheme).adaptive) {
    r.adaptive = true;
    r.criterion = "adaptive step: no step-size limit";
    return r;
  }
  StepSearch s;
  s.dt0 = ref.base.sim.dt;
  s.cap = effective_dt_cap(o, ref.base);
  s.rel = o.dt_rel;
  const StepBracket b = bracket_max_dt(s, [&](double dt) { return dt_trial(ref, scheme, dt, o.dt_tol); });
  r.stable = b.stable;
  r.unstable = b.unstable;
  r.criterion = csv_text(dt_criterion(o, ref));
  if (b.stable) r.deviation_stable = b.at_stable.deviation;
  if (b.unstable) r.failure_unstable = csv_text(b.at_unstable.why);
  r.trials = b.trials;
  if (!b.unstable) r.note = csv_text("no failure up to the cap " + format_number(s.cap) + " s");
  if (!b.stable)
    r.note = csv_text("fails at every step down to sim.dt/" + std::to_string(1 << s.max_halvings));
  add_prediction(r, s, ref);
  return r;
}

}  // namespace

MaxDtResult max_dt_analysis(const StabilityOptions& o, const DtReference& ref, engine::Context& ctx) {
  MaxDtResult r;
  r.criterion = dt_criterion(o, ref);
  const std::vector<std::string> schemes = o.dt_schemes();
  r.rows =
      ctx.map<MaxDtRow>("dt", schemes.size(), [&](std::size_t i) { return max_dt_row(o, ref, schemes[i]); });
  return r;
}

}  // namespace varp::studies
