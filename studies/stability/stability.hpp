// Stability: where the double-VARP closed loop (and the other laws of controller.law) is stable, in
// seven analyses (StabilityOptions::analyses, `--analyses`), each with its own library function:
//   hover  hover_analysis: the closed-loop Jacobian at the hover equilibrium of every controller
//          variant (ControllerVariant: the paper's law in both tau2 frames by default) on
//          controller.plant, its eigenvalues, modes and spectral abscissa (hover.json);
//   drag   drag_analysis: the spectral abscissa against an isotropic drag Gamma = g I, and at the
//          configured drag, with the zero crossing bisected (drag_sweep.csv, drag_crossing.json);
//   dt     max_dt_analysis: the largest stable step of every fixed-step scheme, by doubling then
//          bisection (bracket_max_dt) on a pass/fail criterion against a fine reference flight,
//          and beside it the step where the linearised one-step map at hover has spectral
//          radius 1 (step_map.hpp) (max_dt.csv);
//   gains  gain_map_analysis: a grid over two numeric parameters, per variant (gain_map.csv);
//   basin  basin_analysis: a grid of initial tilt x angular speed x yaw, per variant (basin.csv);
//   floor  floor_analysis: the drag-limited settling floor of the paper's law (settling_floor.hpp):
//          its best slowest hover mode over the search box per channel, and the closed-form
//          abscissa with the base flight flown over the gain planes (C1, mu) and (C2, l2)
//          (floor.json, floor_grid.csv);
//   traps  traps_analysis: the outcome (reached, trapped, collision, other) of the flights from an
//          N x N grid of starts around init.q and from K initial yaws, for the configured obstacles
//          (stability_traps.cpp) (traps.csv, traps_yaw.csv);
//   rate   rate_analysis: the largest stable control period (zero-order hold, no delay, one period
//          of delay, and the configured controller.delay) of every variant, bisected on flights
//          with controller.rate = 1/T and predicted from the sampled-data linearisation at hover
//          (sampled_map.hpp) (rate.csv).
// run_stability runs the selected ones (always in that order); write_stability writes their files
// with config.ini and manifest.json. Every list of evaluations goes through Context::map with typed
// rows, so the results do not depend on the thread or rank count and an interrupted run resumes.
//
//   StabilityOptions o;  o.analyses = {StabilityAnalysis::hover, StabilityAnalysis::drag};
//   engine::Context ctx(2);
//   write_stability(run_stability(o, base, ctx), record, "stability");  // hover.json, drag_*.{csv,json}
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/sim/linearize.hpp"
#include "varp/sim/summary.hpp"
#include "varp/studies/engine/context.hpp"
#include "varp/studies/engine/run_record.hpp"
#include "varp/studies/stability/settling_floor.hpp"

namespace varp::studies {

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

enum class StabilityAnalysis { hover, drag, dt, gains, basin, floor, rate, traps };
const char* to_string(StabilityAnalysis a);
/// "hover", "drag", "dt", "gains", "basin", "floor", "rate", "traps": the order in which run_stability runs them.
const std::vector<std::string>& stability_analysis_names();

/// A controller variant compared by the study: a name and how it changes a Config (law and
/// options).
struct ControllerVariant {
  std::string name;  // e.g. "double-varp/world"
  std::string law;   // controller.law
  Tau2Frame tau2_frame = Tau2Frame::world;
  bool by_default = false;  // in the default list (--variants unset)
  void apply(Config& c) const {
    c.controller.law = law;
    c.controller.tau2_frame = tau2_frame;
  }
  bool operator==(const ControllerVariant&) const = default;
};

/// Every variant available, the paper's law first: double-varp/world, double-varp/body (the
/// default list), then double-varp-damped, so3-varp-full, geometric-se3 (by name or with `all`).
/// To add one, append it here (hover_jacobian handles every law the law registry knows).
const std::vector<ControllerVariant>& controller_variants();
/// The variants with by_default set, in order.
std::vector<ControllerVariant> default_variants();
/// base with the variant's law and options.
Config with_variant(const Config& base, const ControllerVariant& v);

/// "LO:HI:N": N points from LO to HI, both ends included, evenly spaced, or geometrically with
/// `log` ("log:LO:HI:N").
struct SweepRange {
  double lo = 0.0, hi = 0.0;
  int n = 1;
  bool log = false;
  /// The n points, each rounded to 12 significant digits (0.03, not 0.030000000000000006, so that
  /// the values read back from a CSV are the values flown); the ends exactly as given.
  std::vector<double> values() const;
  /// "LO:HI:N" or "log:LO:HI:N" (format_number).
  std::string text() const;
};

/// A grid axis of the gains analysis: a numeric registry parameter ("gains.C1") over a range.
struct GridAxis {
  std::string param;
  SweepRange range;
  std::string text() const { return param + "=" + range.text(); }
};

struct StabilityOptions {
  std::vector<StabilityAnalysis> analyses{StabilityAnalysis::hover, StabilityAnalysis::drag,
                                          StabilityAnalysis::dt};
  std::vector<ControllerVariant> variants = default_variants();  // hover, drag, gains, basin, rate
  double fd_step = kJacobianStep;                                // hover, drag
  SweepRange drag{0.0, 0.2, 41, false};                          // drag: gamma (kg/s)
  // dt
  std::vector<std::string> schemes;  // empty: default_study_schemes()
  double dt_tol = 0.05;              // |q(tf) - q_ref(tf)| bound (m)
  double dt_cap = 0.0;               // largest step tried (s); 0: min(2 s, sim.tf / 10)
  double dt_rel = 0.01;              // bisect to (dt_unstable - dt_stable) <= dt_rel dt_stable
  std::string ref_scheme = "rkmk4";  // the reference flight: ref_scheme at sim.dt / ref_divisor
  int ref_divisor = 16;
  // gains
  GridAxis x{"gains.C1", {1.0, 8.0, 8, false}};
  GridAxis y{"gains.C2", {0.005, 0.05, 10, false}};
  // basin
  SweepRange tilt{0.0, 80.0, 9, false};  // initial tilt about the world x axis (deg)
  SweepRange omega{0.0, 2.0, 9, false};  // initial angular speed about body x (rad/s)
  std::vector<double> yaw{0.0};          // initial yaw (deg)
  // floor
  int floor_points = 21;  // points per axis of each gain plane (log-spaced over the search box)
  // rate: the control period T searched from sim.dt like the step of dt
  double rate_cap = 0.0;   // largest period tried (s); 0: min(2 s, sim.tf / 10)
  double rate_rel = 0.01;  // bisect to (T_unstable - T_stable) <= rate_rel T_stable
  double rate_dt = 0.0;    // the flights' finest step (s): sim.dt = T / ceil(T / rate_dt); 0: sim.dt
  // traps: an N x N grid of starts in the start's horizontal plane (a square of side trap_span
  // centred on init.q), and trap_yaws initial yaws in [-180, 180) deg at init.q
  int trap_grid = 21;
  double trap_span = 4.0;  // (m)
  int trap_yaws = 24;
  std::uint64_t seed = 1;                // the study seed (--seed; nothing here is random)

  bool has(StabilityAnalysis a) const;
  /// schemes, or default_study_schemes() if empty.
  std::vector<std::string> dt_schemes() const;
};

// The option texts of the command line, parsed with messages naming the option (ConfigError).
/// "LO:HI:N" (and "log:LO:HI:N" if allow_log; log_flag: geometric without the prefix).
SweepRange parse_sweep_range(const std::string& opt, std::string_view text, bool log_flag, bool allow_log);
/// "section.key=RANGE" over a numeric registry parameter.
GridAxis parse_grid_axis(const std::string& opt, const std::string& text, bool log_flag);
/// Comma-separated finite numbers.
std::vector<double> parse_number_list(const std::string& opt, const std::string& text);
/// Comma-separated analysis names (duplicates dropped, order kept).
std::vector<StabilityAnalysis> parse_analyses(const std::string& opt, const std::string& text);
/// Comma-separated variant names or `all` (every variant); "" gives default_variants(). Each once,
/// in the order of first mention.
std::vector<ControllerVariant> parse_variants(const std::string& opt, const std::string& text);
/// Comma-separated scheme names; "" gives default_study_schemes().
std::vector<std::string> parse_schemes(const std::string& opt, const std::string& text);

/// dt_cap, or min(2 s, sim.tf / 10) if it is 0.
double effective_dt_cap(const StabilityOptions& o, const Config& base);
/// rate_cap, or min(2 s, sim.tf / 10) if it is 0.
double effective_rate_cap(const StabilityOptions& o, const Config& base);
/// rate_dt, or sim.dt if it is 0.
double effective_rate_dt(const StabilityOptions& o, const Config& base);

/// Refuse options that run_stability cannot use, with a ConfigError naming the option
/// (--fd-step, --drag-sweep, --dt-tol, --dt-cap, --dt-rel, --x, --y, --variants, ...): ranges,
/// distinct grid axes, a grid value or variant that makes base invalid; a sampled base
/// (--controller.rate) for the step analysis, sensor noise or wind (--sensor.*, --wind.*) for the
/// control-period analysis. base is validated by the caller.
void validate_stability(const StabilityOptions& o, const Config& base);

/// Everything that changes the results of run_stability (for Context::begin).
std::string stability_fingerprint(const StabilityOptions& o, const Config& base);

// ---------------------------------------------------------------------------------------------
// hover
// ---------------------------------------------------------------------------------------------

/// The channel of a hover eigenvector: at hover every law's closed loop decouples into horizontal
/// channels (roll/pitch with horizontal position), yaw and vertical.
enum class HoverMode { horizontal, yaw, vertical };
const char* to_string(HoverMode m);
/// The channel carrying most of v (coordinates of `layout`). Throws std::invalid_argument if v's
/// size is not layout.dim().
HoverMode mode_of(const Eigen::VectorXcd& v, const HoverLayout& layout);

/// A spectral abscissa within this of 0 is marginal: eigenvalues on the imaginary axis to the
/// accuracy of the finite-difference Jacobian. Neither stable nor unstable, and no drag crossing
/// is claimed through such a point.
inline constexpr double kMarginalTol = 1e-6;
/// -1 stable, 0 marginal, +1 unstable.
int stability_sign(double abscissa);

/// One variant linearised at hover.
struct HoverVariant {
  ControllerVariant variant;
  std::string plant;  // controller.plant
  HoverLayout layout;
  Eigen::MatrixXd jacobian;    // hover_jacobian at fd_step
  Spectrum spectrum;           // with eigenvectors
  std::vector<HoverMode> modes;  // of the eigenvectors, in spectrum order
  double residual = 0.0;         // hover_residual
  int sign() const { return stability_sign(spectrum.abscissa); }
};

struct HoverResult {
  State equilibrium;  // hover_equilibrium(base)
  std::vector<HoverVariant> variants;  // options order
};

HoverResult hover_analysis(const StabilityOptions& o, const Config& base);

// ---------------------------------------------------------------------------------------------
// drag
// ---------------------------------------------------------------------------------------------

/// Bisection width of the drag crossing (kg/s).
inline constexpr double kCrossingTol = 1e-6;

/// A drag_sweep.csv row: one variant at one drag.
struct DragRow {
  std::string variant;
  bool configured = false;  // vehicle.drag as configured (else isotropic gamma I)
  double gamma = 0.0;       // isotropic only
  Vec3 drag = Vec3::Zero();
  double abscissa = 0.0, lead_re = 0.0, lead_im = 0.0;  // the leading eigenvalue
  HoverMode lead_mode = HoverMode::horizontal;
  std::string to_text() const;  // the CSV row; exact
  static DragRow from_text(std::string_view row);
  bool operator==(const DragRow&) const = default;
};
std::string drag_sweep_header();

/// The drag crossing of one variant: the first sign change of the abscissa between neighbouring
/// sweep points, both off the marginal band, bisected to kCrossingTol; or, without one, the range
/// of the abscissa over the sweep and its marginal points.
struct DragCrossing {
  bool found = false;
  double lo = 0.0, hi = 0.0;              // the final bracket (found)
  double abscissa_lo = 0.0, abscissa_hi = 0.0;
  double sweep_lo = 0.0, sweep_hi = 0.0;  // the neighbouring sweep points it lies between
  int sign_changes = 0;                   // in the sweep
  double min_abscissa = 0.0, max_abscissa = 0.0;  // over the sweep (not found)
  int marginal = 0;                               // sweep points in the marginal band
  double crossing() const { return 0.5 * (lo + hi); }
  std::string to_text() const;  // exact
  static DragCrossing from_text(std::string_view row);
  bool operator==(const DragCrossing&) const = default;
};

/// The crossing of abscissa(gamma) over the sweep points `gammas` (increasing), bisected to tol.
DragCrossing locate_crossing(const std::vector<double>& gammas, const std::function<double(double)>& abscissa,
                             double tol = kCrossingTol);

struct DragResult {
  std::vector<DragRow> sweep;            // per variant: the sweep points, then the configured drag
  std::vector<DragCrossing> crossings;   // per variant
};

DragResult drag_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx);

// ---------------------------------------------------------------------------------------------
// dt
// ---------------------------------------------------------------------------------------------

/// One step tried: whether it meets the criterion, the final position's distance from the
/// reference's, and why not.
struct StepTrial {
  bool pass = false;
  double deviation = 0.0;
  std::string why;
};

/// The search of bracket_max_dt: from dt0, doubled while it passes (at most to cap), or halved
/// while it fails (at most max_halvings times), then bisected until hi - lo <= rel lo.
struct StepSearch {
  double dt0 = 0.0, cap = 0.0, rel = 0.01;
  int max_halvings = 10;
};

/// The largest passing step found (stable) and the smallest failing one above it (unstable).
struct StepBracket {
  std::optional<double> stable, unstable;
  StepTrial at_stable, at_unstable;
  int trials = 0;
};

/// Bracket the largest step that passes `trial` (StepSearch). Without a failure up to the cap,
/// `unstable` is empty; without a pass down to dt0 / 2^max_halvings, `stable` is.
StepBracket bracket_max_dt(const StepSearch& s, const std::function<StepTrial(double)>& trial);

/// The reference of the step criterion: the base with impulse durations pinned to the base step
/// (disturbance.duration = 0 means one step, which would change the forcing with dt), flown with
/// ref_scheme at sim.dt / ref_divisor.
struct DtReference {
  Config base;  // the base of every trial
  double dt = 0.0;
  Vec3 q_final = Vec3::Zero();
};
/// Fly the reference. Throws std::runtime_error if it does not settle (the criterion needs a
/// configuration whose flight settles).
DtReference dt_reference(const StabilityOptions& o, const Config& base);
/// The step criterion in words (max_dt.csv).
std::string dt_criterion(const StabilityOptions& o, const DtReference& ref);
/// Fly ref.base with `scheme` at step dt and judge it: status ok, settled, and the final position
/// within tol of the reference's.
StepTrial dt_trial(const DtReference& ref, const std::string& scheme, double dt, double tol);

/// A max_dt.csv row: one scheme. Text fields hold no commas or line breaks.
struct MaxDtRow {
  std::string scheme;
  bool adaptive = false;  // no step-size limit: every other field but criterion empty
  std::optional<double> stable, unstable;
  std::string criterion;
  std::optional<double> deviation_stable;
  std::string failure_unstable;
  int trials = 0;
  std::string note;
  // The linear prediction (step_map.hpp): the step at which the spectral radius of the scheme's
  // one-step map linearised at hover crosses 1, the radius there (just below 1), and why there is
  // none or why it differs from the bisected flight limit by more than kPredictionAgreement.
  std::optional<double> predicted, predicted_rho;
  std::string predicted_note;
  std::string to_text() const;  // the CSV row; exact
  static MaxDtRow from_text(std::string_view row);
  bool operator==(const MaxDtRow&) const = default;
};
std::string max_dt_header();

/// Relative difference between predicted_max_dt and dt_stable above which a row says why.
inline constexpr double kPredictionAgreement = 0.05;

struct MaxDtResult {
  std::string criterion;
  std::vector<MaxDtRow> rows;  // dt_schemes() order
};

MaxDtResult max_dt_analysis(const StabilityOptions& o, const DtReference& ref, engine::Context& ctx);

// ---------------------------------------------------------------------------------------------
// gains, basin
// ---------------------------------------------------------------------------------------------

/// The flight columns of gain_map.csv and basin.csv, with the success rules evaluated on the
/// flight's Summary.
struct GridFlight {
  FlightStatus status = FlightStatus::ok;
  std::optional<double> time_to_target;
  double final_distance = 0.0, peak_effort = 0.0;
  bool realizable = false;
  double max_tilt_deg = 0.0, t_end = 0.0;
  bool met_target = false, met_target_within_limits = false;  // succeeded(summary, Success::...)
  static GridFlight of(const Summary& s);
  std::string csv() const;       // the CSV columns (grid_flight_header)
  std::string to_text() const;   // csv() and the success flags; exact
  static GridFlight from_text(std::string_view text);
  bool operator==(const GridFlight&) const = default;
};
std::string grid_flight_header();

/// A gain_map.csv row.
struct GainRow {
  std::string law;
  Tau2Frame tau2_frame = Tau2Frame::world;
  double x = 0.0, y = 0.0;
  GridFlight flight;
  std::string csv() const;
  std::string to_text() const;  // exact
  static GainRow from_text(std::string_view text);
  bool operator==(const GainRow&) const = default;
};

struct GainMapResult {
  std::string x_param, y_param;
  std::vector<GainRow> rows;  // variant, then x, then y
  std::size_t settled = 0;    // rows meeting Success::met_target
};

GainMapResult gain_map_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx);

/// base with the variant and the basin's initial condition: R0 = Exp(yaw e_z) Exp(tilt e_x) (tilt
/// about the world x axis, then yaw; angles in degrees), W0 = omega e_x (body x, the tilt axis:
/// omega > 0 increases the tilt).
Config basin_config(const Config& base, const ControllerVariant& v, double yaw_deg, double tilt_deg,
                    double omega);

/// A basin.csv row; success = flight.met_target_within_limits.
struct BasinRow {
  std::string law;
  Tau2Frame tau2_frame = Tau2Frame::world;
  double yaw_deg = 0.0, tilt_deg = 0.0, omega = 0.0;
  GridFlight flight;
  std::string csv() const;
  std::string to_text() const;  // exact
  static BasinRow from_text(std::string_view text);
  bool operator==(const BasinRow&) const = default;
};

struct BasinResult {
  std::vector<BasinRow> rows;  // variant, then yaw, then tilt, then omega
  std::size_t successes = 0;   // rows meeting Success::met_target_within_limits
};

BasinResult basin_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx);

// ---------------------------------------------------------------------------------------------
// floor
// ---------------------------------------------------------------------------------------------

/// A gain plane of the floor analysis: two gains, each over its registry search bounds (log).
struct FloorPlane {
  std::string name;            // "C1-mu"
  std::string x_param, y_param;  // "gains.C1", "gains.mu"
};
/// (C1, mu): where the gains trade speed between the slow and the fast pair; (C2, l2): l2 does not
/// enter the hover linearisation, so only the flights tell what it does.
const std::vector<FloorPlane>& floor_planes();

/// A floor_grid.csv row: the paper's law at one point of a plane.
struct FloorRow {
  std::string plane;
  double x = 0.0, y = 0.0;
  Vec3 abscissa = Vec3::Zero();    // channel_abscissae of the closed form (x, y, z)
  double fast_x = 0.0;             // the x quartic's fastest real part
  std::optional<double> estimate;  // channel_settling_floor_s at these rates (all negative only)
  GridFlight flight;               // the base flight with these gains
  std::string csv() const;
  std::string to_text() const;  // exact
  static FloorRow from_text(std::string_view text);
  bool operator==(const FloorRow&) const = default;
};
std::string floor_grid_header();

struct FloorResult {
  BoxFloor best;                    // best_over_box(base, search_box())
  FloorBox box;
  Vec3 base_abscissa = Vec3::Zero();  // at the base gains
  Vec3 delta = Vec3::Zero();          // the base flight's final target - init.q
  double flight_floor_s = 0.0;        // flight_settling_floor_s(base)
  GridFlight base_flight;             // the base flight with the paper's law
  std::vector<FloorRow> rows;         // plane, then x, then y
};

/// The paper's law (double-varp, tau2 as configured) on base's plant and scenario.
FloorResult floor_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx);

// ---------------------------------------------------------------------------------------------
// rate
// ---------------------------------------------------------------------------------------------

/// The delay of a rate row: none, one control period (d = T as T varies), or the configured
/// controller.delay (fixed seconds).
enum class RateDelay { none, one_period, fixed };
const char* to_string(RateDelay d);  // "none", "one-period", "fixed"

/// base with the variant, sampled at 1/T with the delay d and integrated with rkmk4 at the largest
/// step dividing T that does not exceed fine_dt (sim.dt = T / ceil(T / fine_dt)); impulse durations
/// pinned to base's sim.dt (disturbance.duration = 0 means one step, which would change with T).
Config rate_config(const Config& base, const ControllerVariant& v, double T, double d, double fine_dt);

/// The simulated criterion of the rate analysis: it judges stability, not accuracy. A flight passes
/// if it ends with status ok and, of its distance to the target and of each body rate |W_x|, |W_y|,
/// |W_z|, the largest value over the last quarter of [0, sim.tf] is below the largest over the
/// quarter before (the envelope decays), or below kRateFloor (settled to round-off).
StepTrial rate_trial(const Config& c);
inline constexpr double kRateFloor = 1e-9;
/// The criterion in words (rate.csv).
std::string rate_criterion();

/// A rate.csv row: one variant at one delay. Text fields hold no commas or line breaks.
struct RateRow {
  std::string variant;
  RateDelay delay = RateDelay::none;
  double delay_s = 0.0;  // fixed only
  std::optional<double> stable, unstable;  // the simulated bracket of the period (s)
  std::string criterion;  // rate_criterion()
  std::string failure_unstable;
  int trials = 0;
  std::optional<double> predicted, predicted_rho;  // the sampled-data prediction (sampled_map.hpp)
  // Why there is no prediction or no bracket, or why the two differ by more than
  // kPredictionAgreement; empty where they agree.
  std::string note;
  /// The delay at period T.
  double delay_at(double T) const;
  /// "no delay", "one-period delay", "delay 0.02 s" (summary lines).
  std::string delay_text() const;
  std::string to_text() const;  // the CSV row; exact
  static RateRow from_text(std::string_view row);
  bool operator==(const RateRow&) const = default;
};
std::string rate_header();

struct RateResult {
  std::string criterion;
  std::vector<RateRow> rows;  // variant, then delay: none, one-period, fixed (if controller.delay > 0)
};

RateResult rate_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx);

// ---------------------------------------------------------------------------------------------
// traps
// ---------------------------------------------------------------------------------------------

/// What a flight of the trap map did: reached (met_target), trapped (status trapped: a local
/// minimum of the field, docs/obstacles.md), collision, other (any other status, or ok without
/// settling by sim.tf); inside: the start lies inside an obstacle (clearance <= 0), not flown.
enum class TrapOutcome { reached, trapped, collision, other, inside };
const char* to_string(TrapOutcome o);
TrapOutcome trap_outcome(const Summary& s);

/// A traps.csv / traps_yaw.csv row: one start (position and initial yaw) and its flight.
struct TrapRow {
  Vec3 q0 = Vec3::Zero();  // start (m)
  double yaw_deg = 0.0;    // initial yaw about the world z axis, composed with init.rotvec (deg)
  double start_clearance = 0.0;  // min_j s_j(q0) (m); +inf without obstacles (written empty)
  TrapOutcome outcome = TrapOutcome::other;
  FlightStatus status = FlightStatus::ok;  // inside: ok, not flown
  std::optional<double> time_to_target;
  double final_distance = 0.0, t_end = 0.0;
  std::optional<double> min_clearance;  // over the flight (m)
  std::string csv() const;  // the CSV row; exact
  std::string to_text() const { return csv(); }
  static TrapRow from_text(std::string_view row);
  bool operator==(const TrapRow&) const = default;
};
std::string trap_header();

/// The start grid's points: trap_grid values per axis over [x0 - span/2, x0 + span/2] (and y).
std::vector<double> trap_axis(const StabilityOptions& o, double centre_m);
/// The trap_yaws yaws -180 + 360 k / K (deg), k = 0..K-1.
std::vector<double> trap_yaws(const StabilityOptions& o);
/// base started at q0 with the initial attitude Exp(yaw e_z) Exp(init.rotvec) (init.random off).
Config trap_config(const Config& base, const Vec3& q0, double yaw_deg);

struct TrapResult {
  std::vector<TrapRow> grid;  // x, then y (traps.csv)
  std::vector<TrapRow> yaw;   // yaw order (traps_yaw.csv)
  /// Rows per outcome (reached, trapped, collision, other, inside) over grid, then yaw.
  std::array<std::size_t, 5> grid_counts{}, yaw_counts{};
};

/// The flights of both maps through ctx.map (independent of the thread and rank count).
TrapResult traps_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx);

// ---------------------------------------------------------------------------------------------
// The study
// ---------------------------------------------------------------------------------------------

struct StabilityResult {
  StabilityOptions options;
  Config base;
  std::optional<HoverResult> hover;
  std::optional<DragResult> drag;
  std::optional<MaxDtResult> dt;
  std::optional<GainMapResult> gains;
  std::optional<BasinResult> basin;
  std::optional<FloorResult> floor;
  std::optional<RateResult> rate;
  std::optional<TrapResult> traps;
};

/// Validate the options (validate_stability; base is validated by the caller), fly the dt
/// reference before anything is evaluated (a reference that does not settle is refused before a
/// partial run exists), then run the selected analyses in the order of stability_analysis_names().
StabilityResult run_stability(const StabilityOptions& o, const Config& base, engine::Context& ctx);

/// The files of r, in order: those of its analyses, then config.ini and manifest.json.
std::vector<std::string> stability_files(const StabilityResult& r);

/// Write them into out (a results directory, replaced as a whole; rank 0 only).
void write_stability(const StabilityResult& r, const engine::RunRecord& run,
                     const std::filesystem::path& out);

/// The summary lines of `varp stability` (hover abscissae, drag crossings, step brackets, grid
/// counts), in analysis order.
std::vector<std::string> stability_summary(const StabilityResult& r);

}  // namespace varp::studies
