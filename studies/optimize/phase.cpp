// One NLopt run (phase.hpp).
#include "varp/studies/optimize/phase.hpp"
#include "varp/sim/number_text.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace varp::studies {

namespace {

nlopt::opt make_opt(const std::string& name, unsigned n) {
  static const std::map<std::string, nlopt::algorithm> m{
      {"GN_ISRES", nlopt::GN_ISRES},       {"LN_COBYLA", nlopt::LN_COBYLA},
      {"LN_SBPLX", nlopt::LN_SBPLX},       {"LN_BOBYQA", nlopt::LN_BOBYQA},
      {"GN_DIRECT_L", nlopt::GN_DIRECT_L}, {"GN_CRS2_LM", nlopt::GN_CRS2_LM},
      {"AUGLAG", nlopt::AUGLAG}};
  nlopt::opt opt(m.at(name), n);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  return opt;
}

/// The subproblem optimizer of AUGLAG/<local> with a budget of a quarter of the phase's (at
/// least 2 n + 2 evaluations).
nlopt::opt make_local(const std::string& local, unsigned n, std::size_t budget) {
  nlopt::opt opt = make_opt(local, n);
  opt.set_maxeval(static_cast<int>(std::max<std::size_t>(budget / 4, 2 * n + 2)));
  opt.set_xtol_abs(1e-4);
  opt.set_ftol_rel(1e-6);
  if (local != "GN_DIRECT_L" && local != "GN_CRS2_LM") opt.set_initial_step(0.1);
  return opt;
}

std::string result_text(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "SUCCESS";
    case nlopt::STOPVAL_REACHED: return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED: return "FTOL_REACHED";
    case nlopt::XTOL_REACHED: return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED: return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED: return "MAXTIME_REACHED";
    default: return "NLOPT_RESULT_" + std::to_string(static_cast<int>(r));
  }
}

}  // namespace

Evaluation SetEvaluator::evaluate(const std::vector<double>& x, std::optional<double> effort_bound) {
  const auto t0 = std::chrono::steady_clock::now();
  Evaluation e = blocks_ > 0 ? aggregate_robust(x, fly(flights_, x), blocks_, o_, quantile_, w_min_, effort_bound)
                             : aggregate(x, fly(flights_, x), o_, w_min_, effort_bound);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++count_;
  return e;
}

std::size_t Phase::constraint_count() const {
  return 4 + (ev_.spec().max_tilt ? 1 : 0) + (ev_.spec().min_clearance ? 1 : 0) + (effort_bound_ ? 1 : 0);
}

std::string Phase::run(const std::string& algorithm, std::vector<double> u0, double max_time,
                       std::size_t population) {
  const auto n = static_cast<unsigned>(u0.size());
  const std::size_t slash = algorithm.find('/');
  nlopt::opt opt = make_opt(slash == std::string::npos ? algorithm : algorithm.substr(0, slash), n);
  opt.set_min_objective(&Phase::objective_cb, this);
  opt.add_inequality_mconstraint(&Phase::constraint_cb, this, std::vector<double>(constraint_count(), 0.0));
  opt.set_maxeval(static_cast<int>(budget_));
  if (max_time > 0.0) opt.set_maxtime(max_time);
  if (algorithm == "GN_ISRES" && population > 0) opt.set_population(static_cast<unsigned>(population));
  if (algorithm == "LN_COBYLA") {
    opt.set_initial_step(0.1);
    opt.set_xtol_abs(1e-4);
  }
  if (slash != std::string::npos) {
    opt.set_local_optimizer(make_local(algorithm.substr(slash + 1), n, budget_));
    opt.set_xtol_abs(1e-4);
  }
  for (auto& u : u0) u = std::clamp(u, 0.0, 1.0);
  double f = 0.0;
  std::string result;
  // The callbacks stop NLopt by throwing nlopt::forced_stop: at the budget (stopped_for_budget_),
  // or after an evaluation threw (error_ keeps that exception, rethrown here once NLopt has
  // unwound). Any other exception is NLopt's own failure.
  try {
    result = result_text(opt.optimize(u0, f));
  } catch (const nlopt::forced_stop&) {
    result = stopped_for_budget_ ? "MAXEVAL_REACHED" : "FORCED_STOP";
  } catch (const nlopt::roundoff_limited&) {
    result = "ROUNDOFF_LIMITED";
  } catch (const std::exception& e) {
    if (!error_) throw std::runtime_error(std::string("NLopt (") + algorithm + "): " + e.what());
  }
  if (error_) std::rethrow_exception(error_);
  if (progress_) std::fprintf(stderr, "\n");
  return result;
}

const Evaluation* Phase::at(const double* u, std::size_t n) {
  std::vector<double> key(u, u + n);
  if (const auto it = cache_.find(key); it != cache_.end()) return &history_[it->second].e;
  if (evals_ >= budget_) {
    stopped_for_budget_ = true;
    throw nlopt::forced_stop();
  }
  std::vector<double> x(n);
  for (std::size_t j = 0; j < n; ++j) x[j] = ev_.vars()[j].from_unit(u[j]);
  Evaluation e = ev_.evaluate(x, effort_bound_);
  ++evals_;
  history_.push_back({history_.size() + 1, name_, std::move(e)});
  cache_[key] = history_.size() - 1;
  if (progress_) show_progress();
  return &history_.back().e;
}

void Phase::show_progress() const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& h : history_)
    if (h.e.feasible()) best = std::min(best, h.e.objective);
  std::fprintf(stderr, "\roptimize %s: %zu/%zu evaluations, best feasible objective %s   ", name_.c_str(), evals_,
               budget_, report_number(best).c_str());
  std::fflush(stderr);
}

// Both callbacks let nlopt::forced_stop through (the budget) and turn any other exception into
// one, keeping the first in error_: NLopt's C++ wrapper would replace it by a bare failure code
// (its message lost), so Phase::run rethrows the original once NLopt has returned.
double Phase::objective_cb(unsigned n, const double* u, double* grad, void* data) {
  auto* self = static_cast<Phase*>(data);
  (void)grad;  // derivative-free algorithms only
  try {
    const Evaluation* e = self->at(u, n);
    return self->time_only_ ? e->time_agg : e->objective;
  } catch (const nlopt::forced_stop&) {
    throw;
  } catch (...) {
    if (!self->error_) self->error_ = std::current_exception();
    throw nlopt::forced_stop();
  }
}

void Phase::constraint_cb(unsigned m, double* c, unsigned n, const double* u, double* grad, void* data) {
  auto* self = static_cast<Phase*>(data);
  (void)grad;
  try {
    const Evaluation* e = self->at(u, n);
    for (unsigned i = 0; i < m; ++i) c[i] = nlopt_value(e->c[i]);
  } catch (const nlopt::forced_stop&) {
    throw;
  } catch (...) {
    if (!self->error_) self->error_ = std::current_exception();
    throw nlopt::forced_stop();
  }
}

}  // namespace varp::studies
