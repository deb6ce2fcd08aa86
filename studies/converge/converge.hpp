// Convergence study: the error of each scheme against a reference solution over a step sequence
// (fixed-step schemes) or a tolerance sequence (adaptive and SUNDIALS schemes, rtol = atol), the
// estimated orders (least-squares slope over the asymptotic range), invariants, work-precision and
// the cost to reach the errors 1e-4, 1e-6, 1e-8.
//
// Problems (ConvergeOptions::problem):
//  - flight: the configured closed loop (controller.law on controller.plant, with the targets and
//    impulses of the Config; make_system) on [0, sim.tf]; references: arkode-v8-expc at rtol 1e-13
//    (primary) and rkmk4 at a quarter of the finest dt (secondary); their difference is the
//    reference's own accuracy estimate.
//  - rigid-body: the torque-free axisymmetric body (varp/loops/rigid_body.hpp) with J = (Jx, Jy, Jz)
//    of the vehicle, R0 = Exp(init.rotvec), W0 = init.omega; references: the closed form (primary)
//    and arkode-v8-expc at rtol 1e-13 (secondary).
//  - so3-varp: the pure SO(3)-VARP of eq. (16) with alpha = 0, an attractive attitude I (C_a =
//    gains.C1, l_a = 1) and a repulsive one Exp(pi/2 e_x) (C_r = 0.5, l_r = 0.5), mu = gains.mu,
//    R0 = Exp(init.rotvec), W0 = init.omega; references as for flight. Its Lyapunov energy drift
//    E(T) - E(0) + 2 mu int |W|^2 dt (0 for the exact flow) is reported.
// Error = |Log(R_ref^T R)| + |x - x_ref| at the final time (x = W for the SO(3) problems, the whole
// Euclidean part of the loop's state for the flight: W, q, v, the law's reference states, motors).
//
// Outputs (write_converge): convergence.csv, work_precision.csv, orders.json, cost_to_reach.csv,
// reference.json, config.ini, manifest.json.
//
//   ConvergeOptions o;  o.problem = "rigid-body";  o.schemes = {"lie-euler", "rkmk4"};
//   engine::Context ctx(2);
//   const ConvergeResult r = run_converge(o, cfg, ctx);   // r.orders[i].estimate.fit->slope
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "varp/integrators/order_fit.hpp"
#include "varp/sim/config.hpp"
#include "varp/sim/system.hpp"
#include "varp/studies/engine/context.hpp"
#include "varp/studies/engine/run_record.hpp"

namespace varp::studies {

/// The problems, in order: flight, rigid-body, so3-varp.
const std::vector<std::string>& converge_problems();

/// Every scheme but the negative controls: the schemes of a study that names none.
std::vector<std::string> converge_default_schemes();

struct ConvergeOptions {
  std::string problem = "flight";
  std::vector<std::string> schemes = converge_default_schemes();
  std::vector<double> dts{0.04, 0.02, 0.01, 0.005, 0.0025, 0.00125};  // fixed-step schemes (s)
  std::vector<double> tols{1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};  // adaptive: rtol = atol
  int repeats = 3;         // timed repetitions per run (the median wall time is reported)
  std::uint64_t seed = 1;  // recorded in the manifest (every problem is deterministic)
};

/// One run of one scheme at one step or tolerance: a row of convergence.csv (and, with its wall
/// time, of work_precision.csv).
struct ConvergeRun {
  std::string scheme;
  bool adaptive = false;  // kind "tol" (h = rtol = atol) or "dt" (h = the step)
  double h = 0.0;
  double error = std::numeric_limits<double>::quiet_NaN();  // nan when the scheme failed
  std::size_t steps = 0, rhs_evals = 0, rejected = 0, projections = 0, chart_switches = 0;
  double orth_defect = 0.0;  // max ||R^T R - I||_F along the run
  double energy_drift = std::numeric_limits<double>::quiet_NaN();  // so3-varp only
  bool failed = false;       // status "failed": the scheme could not continue (IntegratorFailure)
  double wall_s = 0.0;       // median over the repeats (a measurement)

  const char* kind() const { return adaptive ? "tol" : "dt"; }
  const char* status() const { return failed ? "failed" : "ok"; }
  /// The convergence.csv row (no newline): every column but wall_s.
  std::string csv_row() const;
  /// csv_row() and wall_s; from_text(to_text()) gives back the same run, to the last bit.
  std::string to_text() const;
  static ConvergeRun from_text(std::string_view text);
};

/// convergence.csv's header (no newline).
std::string converge_run_header();

/// The order of a scheme fitted over the asymptotic range of its (h, error) points.
struct OrderEstimate {
  std::optional<SlopeFit> fit;  // none: fewer than two errors above the floor (see note)
  double h_min = 0.0, h_max = 0.0;  // the range of h the fit used
  std::string note;
};

/// The asymptotic range: the points with a finite error above `floor`, then the coarsest dropped
/// while the fit is poor (RMS residual > 0.05) and more than three remain; the least-squares slope
/// of log(error) against log(h) over what is left.
OrderEstimate estimate_order(std::vector<std::pair<double, double>> h_error, double floor);

/// The cost at error `target` on an (error, cost) curve: the log-log interpolation between the two
/// points that bracket it (a single point: its cost if its error is at most target); none if no
/// pair brackets target or a bracketing value is not positive.
std::optional<double> cost_at(std::vector<std::pair<double, double>> error_cost, double target);

/// The target errors of cost_to_reach.csv: 1e-4, 1e-6, 1e-8, 1e-10 (the last one where the
/// high-order schemes, rkmk8 and arkode-v8-expc, part from the rest).
const std::vector<double>& converge_cost_targets();

/// The cost of a scheme to reach one target error (interpolated on its runs; none if not reached).
struct CostToReach {
  double target = 0.0;
  std::optional<double> rhs_evals, wall_s;
};

/// A scheme's entry of orders.json and its rows of cost_to_reach.csv.
struct SchemeOrder {
  std::string scheme;
  bool adaptive = false;
  int nominal_order = 0;
  OrderEstimate estimate;
  std::vector<CostToReach> costs;  // one per converge_cost_targets()
  /// A fixed-step scheme whose fitted order is more than 0.2 below its nominal one (it is not what
  /// it claims, or the range is not asymptotic: see the residual and range). Adaptive schemes and
  /// schemes without a fit: none.
  std::optional<bool> deficient() const;
};

/// The errors under which orders are not fitted: max(100 x the reference difference, 1e-13).
double converge_error_floor(double reference_difference);

/// The orders and costs of each of `schemes` (in that order) from its runs.
std::vector<SchemeOrder> scheme_orders(const std::vector<ConvergeRun>& runs,
                                       const std::vector<std::string>& schemes, double floor);

/// The two reference solutions at tf and how they were computed.
struct ConvergeReference {
  std::string primary, secondary;       // "arkode-v8-expc rtol=1e-13 atol=1e-14", "rkmk4 dt=...", ...
  DynamicState primary_state, secondary_state;
  double difference = 0.0;              // their error: the reference's own accuracy estimate
  double floor = 0.0;                   // converge_error_floor(difference)
};

struct ConvergeResult {
  ConvergeOptions options;
  Config config;
  double tf = 0.0;
  int state_dim = 0;        // n of the problem's SO(3) x R^n
  ConvergeReference reference;
  std::vector<ConvergeRun> runs;    // by scheme, then by h in the order given
  std::vector<SchemeOrder> orders;  // by scheme
  int threads = 1, ranks = 1;
  std::size_t evaluated = 0, resumed = 0;  // runs computed by this process / taken from the partial logs
};

/// Refuse what run_converge would refuse, before any computation: an unknown problem (--problem),
/// a rigid body without Jx == Jy, a problem that starts at an undisturbed equilibrium (with the
/// options that move it off), unknown schemes (--schemes), steps or tolerances that are not
/// positive (--dts, --tols), empty lists, a step above sim.tf, --repeats < 1, a sampled controller
/// on the flight problem (--controller.rate: the study is of the continuous loop). Throws ConfigError naming the
/// option. cfg: validated by the caller.
void check_converge(const ConvergeOptions& o, const Config& cfg);

/// Everything that changes the results of run_converge (for Context::resume_in).
std::string converge_fingerprint(const ConvergeOptions& o, const Config& cfg);

/// Run the study (check_converge first). The runs are resumable items of ctx ("runs").
ConvergeResult run_converge(const ConvergeOptions& o, const Config& cfg, engine::Context& ctx);

/// The files of a run, in order.
const std::vector<std::string>& converge_files();

/// Write them into out (a results directory, replaced as a whole; rank 0 only).
void write_converge(const ConvergeResult& r, const engine::RunRecord& run, const std::filesystem::path& out);

}  // namespace varp::studies
