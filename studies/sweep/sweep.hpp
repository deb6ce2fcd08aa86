// Parameter studies in the manner of Dakota's parameter-study methods over any set of numeric
// `section.key` parameters (ParamType::number; a bare key such as C1 names gains.C1 when it is
// unique). Every point is one flight of the base configuration with the point's values set; the
// flights keep the base sim.seed (common random numbers: with init.random every point starts from
// the same random state).
//
// Methods and their points (parameters in the order they are first named):
//   list      points "C1=2,C2=0.01; C1=4,C2=0.02" (every point sets the same parameters), or a
//             points file: CSV, a header of parameter names, one point per line ('#' comments and
//             blank lines skipped).
//   vector    from "a=v,..." to "a=v,..." in N steps: N+1 points x_k = from + (k/N) (to - from),
//             both end points exact.
//   centered  center "a=v,...", step sizes "a=d,...", K steps per axis: the center, then for each
//             parameter in turn c - K d, ..., c - d, c + d, ..., c + K d (2 K d + 1 points).
//   grid      bounds "a=lo:hi,..." and partitions "a=n,..." (or one n for all): n + 1 equally spaced
//             values per axis (end points exact), the full tensor grid, the first parameter fastest.
//   lhs       bounds, N samples, seed S: Latin hypercube; with varp::Rng(derive_seed(S, 0)), for each
//             parameter in turn a Fisher-Yates permutation p of the N strata (k from N-1 down to 1,
//             j = floor(u (k + 1))), then x_i = lo + (hi - lo) (p_i + u_i) / N.
// Responses (default all): the metrics of metric_names(). Success of a point: Success::met_target
// (summary.hpp: status ok and settled).
//
// Outputs (write_sweep): sweep.csv (index, the parameter values, status, the responses; an empty
// cell for a time that never happened; shortest round-trip numbers), summary.json (counts),
// config.ini (the base configuration), manifest.json.
//
//   SweepOptions o;  o.method = "grid";  o.bounds = "C1=2:6,C2=0.01:0.04";  o.partitions = "3";
//   engine::Context ctx(2);
//   const SweepResult r = run_sweep(o, base, ctx);   // r.points[k].responses, r.successes
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/summary.hpp"
#include "varp/studies/engine/context.hpp"
#include "varp/studies/engine/run_record.hpp"

namespace varp::studies {

/// The methods, in order: list, vector, centered, grid, lhs.
const std::vector<std::string>& sweep_methods();

/// The options of a sweep. The method's options are texts in the syntax of the command line
/// ("C1=2,C2=0.01", "C1=2:6", ...; nullopt = not given): parsing them needs the parameter
/// registry, and their errors name the option (`--bounds: lower bound 5 above upper bound 1 ...`).
struct SweepOptions {
  std::string method;  // one of sweep_methods()
  std::optional<std::string> points, points_file;                  // list (exactly one)
  std::optional<std::string> from, to, steps;                      // vector
  std::optional<std::string> center, step_sizes, steps_per_axis;   // centered
  std::optional<std::string> bounds, partitions;                   // grid (both), lhs (bounds)
  std::size_t samples = 10;                                        // lhs
  bool samples_given = false;  // --samples given by the user (refused for a method other than lhs)
  std::uint64_t seed = 1;                                          // lhs: the design's seed
  std::vector<std::string> responses = metric_names();             // recorded metrics, in order
};

/// Refuse a method not in sweep_methods() (ConfigError naming --method).
void check_sweep_method(const std::string& method);

/// What is wrong with the choice of method options in o ("" if nothing): an option given that the
/// method does not use ("--steps is not used by --method lhs (it is for --method vector)"), or one
/// it needs missing ("--method grid needs --partitions"). The command line reports it as a usage
/// error; make_sweep_design throws it as a ConfigError.
std::string sweep_usage_problem(const SweepOptions& o);

/// The design: parameters (columns) and points (rows, one value per parameter).
struct SweepDesign {
  std::vector<const ParamSpec*> params;
  std::vector<std::vector<double>> points;
};

/// The numeric parameter `name` (full name, or a key unique across sections); ConfigError naming
/// `opt` for an unknown, ambiguous or non-numeric one.
const ParamSpec& sweep_parameter(const std::string& opt, std::string_view name);

/// Per-parameter closed intervals [lo, hi] (lo <= hi), in the order named.
struct SweepBounds {
  std::vector<const ParamSpec*> params;
  std::vector<double> lo, hi;
};
SweepBounds parse_sweep_bounds(const std::string& text);  // "a=lo:hi,..." (errors name --bounds)

// The designs of the methods from typed values (the option parsers end in these).
SweepDesign vector_design(const std::vector<const ParamSpec*>& params, const std::vector<double>& from,
                          const std::vector<double>& to, int steps);
SweepDesign centered_design(const std::vector<const ParamSpec*>& params, const std::vector<double>& center,
                            const std::vector<double>& step_sizes, int steps_per_axis);
SweepDesign grid_design(const SweepBounds& b, const std::vector<int>& partitions);
SweepDesign lhs_design(const SweepBounds& b, std::size_t samples, std::uint64_t seed);

/// The design of o's method from its option texts. Throws ConfigError naming the option (a missing
/// option of the method: "--method grid needs --partitions").
SweepDesign make_sweep_design(const SweepOptions& o);

/// Refuse an unknown or repeated response (ConfigError naming --responses).
void check_sweep_responses(const std::vector<std::string>& responses);

/// "gains.C1=2,gains.C2=0.01": point k of d (for messages and the fingerprint).
std::string sweep_point_text(const SweepDesign& d, std::size_t k);

/// A sweep ready to fly: options, design and the base configuration, every point checked.
struct SweepPlan {
  SweepOptions options;
  SweepDesign design;
  Config base;

  /// The configuration of point k: base with the point's values set.
  Config point_config(std::size_t k) const;
};

/// Check o and base (validated by the caller), make the design and refuse, before any flight, a
/// point that is not a valid configuration (`sweep point 3 (gains.C1=-1): --gains.C1: ...`; the
/// rows' own checks of the swept parameters, then the cross checks) and a sweep whose every point
/// measures nothing (trivial_flight_reason).
SweepPlan plan_sweep(const SweepOptions& o, const Config& base);
/// The same checks for a design made in C++ (o.method only names it in summary.json; o's method
/// option texts are not read).
SweepPlan plan_sweep(const SweepOptions& o, SweepDesign design, const Config& base);

/// One point of the sweep: a sweep.csv row, and whether its flight succeeded.
struct SweepPoint {
  std::size_t index = 0;
  std::vector<double> values;  // the design's parameters, in order
  FlightStatus status = FlightStatus::ok;
  std::vector<std::optional<double>> responses;  // the plan's responses (none: a time that never happened)
  bool success = false;                          // succeeded(flight, Success::met_target)

  static SweepPoint of(std::size_t index, const std::vector<double>& values, const Summary& s,
                       const std::vector<std::string>& responses);
  /// The sweep.csv row (no newline).
  std::string csv_row() const;
  /// csv_row(), the number of values and the success; from_text(to_text()) gives back the point.
  std::string to_text() const;
  static SweepPoint from_text(std::string_view text);
  bool operator==(const SweepPoint&) const = default;
};

/// sweep.csv's header (no newline): index, the parameters, status, the responses.
std::string sweep_header(const SweepPlan& plan);

struct SweepResult {
  SweepPlan plan;
  std::vector<SweepPoint> points;                // index order
  std::map<std::string, std::size_t> by_status;  // every status, also those with 0 points
  std::vector<std::size_t> missing;              // per response: the points without a value
  std::size_t successes = 0;                     // points with success (Success::met_target)
  std::size_t evaluated = 0, resumed = 0;        // by this process / from the partial logs
};

/// Everything that changes the results of run_sweep (for Context::resume_in).
std::string sweep_fingerprint(const SweepPlan& plan);

/// Fly the points of the plan.
SweepResult run_sweep(const SweepPlan& plan, engine::Context& ctx);
/// plan_sweep, then fly it.
SweepResult run_sweep(const SweepOptions& o, const Config& base, engine::Context& ctx);

/// The files of a run, in order: sweep.csv, summary.json, config.ini, manifest.json.
const std::vector<std::string>& sweep_files();

/// Write them into out (a results directory, replaced as a whole; rank 0 only). Returns the
/// directory written (out without a trailing separator).
std::filesystem::path write_sweep(const SweepResult& r, const engine::RunRecord& run,
                                  const std::filesystem::path& out);

}  // namespace varp::studies
