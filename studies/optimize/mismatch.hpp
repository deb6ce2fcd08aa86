// Robust gains (`varp optimize --robust K`): the seeded model mismatches and disturbances a robust
// search flies every flight of its set under, and the aggregate over them.
//
// A mismatch is a true vehicle that differs from the one the controller believes. The controller's
// copy (model.*, ModelOverrides) stays at the configured values m0, and the vehicle is drawn around
// them: vehicle.mass = m0 (1 + d), d uniform in [-mass, mass], the same for Jx, Jy and Jz (each its
// own draw), and vehicle.motor_tau uniform in [LO, HI]. The controller has no motor model: the time
// constant exists on the rotors plant only, and the ideal plant ignores it.
//
// The dimensions are a table (mismatch_dimensions), one row each; mismatch k of a set draws one
// value per row, in table order, from Rng(derive_seed(seed, offset + k)). A row added at the end of
// the table (wind, sensor noise) leaves the draws of the rows before it unchanged.
//
// The robust objective is the q-quantile over the K mismatches of the per-mismatch objective (the
// --aggregate of its flights, by default their mean); q = 1 is the worst case. The constraints take
// the worst over every flight under every mismatch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/studies/optimize/objective.hpp"

namespace varp::studies {

constexpr std::uint64_t kMismatchOffset = 2000000;         // search mismatch k: derive_seed(seed, offset + k)
constexpr std::uint64_t kHeldOutMismatchOffset = 3000000;  // held-out mismatch k
constexpr std::size_t kMaxMismatches = 1000;               // --robust K: at most this many

struct MismatchRanges {
  double mass = 0.10;     // --mass-mismatch: the relative half-width of vehicle.mass
  double inertia = 0.20;  // --inertia-mismatch: of each of vehicle.Jx, Jy, Jz
  double tau_lo = 0.025, tau_hi = 0.1;  // --motor-tau-range LO:HI (s): half to twice the default 0.05 s
};

struct RobustOptions {
  std::size_t mismatches = 0;  // --robust K (0: no robust search)
  double quantile = 1.0;       // --robust-quantile q in (0, 1]; 1 = the worst case
  MismatchRanges ranges;
  bool enabled() const { return mismatches > 0; }
};

/// Refuse a robust set out of range: ConfigError naming --robust (more than kMaxMismatches),
/// --robust-quantile (outside (0, 1]), --mass-mismatch and --inertia-mismatch (outside [0, 1)) or
/// --motor-tau-range (not 0 <= LO <= HI, finite), in that order.
void check_robust_options(const RobustOptions& o);

/// One dimension of the mismatch: a row of the table.
struct MismatchDimension {
  const char* name;    // the parameter it perturbs, the column of mismatches.csv
  const char* option;  // the option giving its range
  const char* drawn;   // what the draw is, in words
  std::pair<double, double> (*range)(const MismatchRanges&);  // the draw is uniform in [lo, hi]
  void (*apply)(Config& c, double value);                     // after the decision variables
};

/// The rows: vehicle.mass, vehicle.Jx, vehicle.Jy, vehicle.Jz (relative deviations d, the vehicle's
/// value m0 (1 + d) with model.* pinned to m0), vehicle.motor_tau (seconds).
const std::vector<MismatchDimension>& mismatch_dimensions();

struct Mismatch {
  std::size_t index = 0;       // k in its set
  std::uint64_t seed = 0;      // derive_seed(seed, offset + k)
  std::vector<double> values;  // one per row of mismatch_dimensions()
};

/// `count` mismatches, mismatch k drawn from Rng(derive_seed(seed, offset + k)).
std::vector<Mismatch> draw_mismatches(const MismatchRanges& r, std::uint64_t seed, std::size_t count,
                                      std::uint64_t offset);

/// Apply m to c: every row's apply, in table order.
void apply_mismatch(const Mismatch& m, Config& c);

/// The index of the q-quantile of values: the ceil(q K)-th smallest of the K values (q = 1: the
/// largest), the first of equal ones; a NaN ranks as +infinity. values must not be empty and q must be in (0, 1].
std::size_t quantile_index(const std::vector<double>& values, double q);

/// The robust evaluation of flights = K blocks of equal size, block k flown under mismatch k: the
/// objective, its terms and the aggregated time and effort are those of the q-quantile block (each
/// block's objective by aggregate()); settled, flights and the constraints cover every flight.
Evaluation aggregate_robust(std::vector<double> x, std::vector<FlightResult> flights, std::size_t blocks,
                            const ObjectiveSpec& o, double q, double w_min,
                            std::optional<double> effort_bound = std::nullopt);

/// The per-block objectives of aggregate_robust's flights, in block order.
std::vector<double> block_objectives(const std::vector<FlightResult>& flights, std::size_t blocks,
                                     const ObjectiveSpec& o, double w_min);

}  // namespace varp::studies
