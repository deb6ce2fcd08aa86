// The model mismatches of a robust search and their aggregate (mismatch.hpp).
#include "varp/studies/optimize/mismatch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "varp/model/random.hpp"
#include "varp/sim/number_text.hpp"

namespace varp::studies {

namespace {

/// The vehicle's value of a parameter the controller also knows: m0 (1 + d), with the controller's
/// copy pinned to m0 (its configured value, model.* or else the vehicle's).
template <double VehicleParams::*V, std::optional<double> ModelOverrides::*M>
void scale_true_value(Config& c, double d) {
  const double m0 = (c.model.*M).value_or(c.vehicle.*V);
  c.model.*M = m0;
  c.vehicle.*V = m0 * (1.0 + d);
}

std::pair<double, double> mass_range(const MismatchRanges& r) { return {-r.mass, r.mass}; }
std::pair<double, double> inertia_range(const MismatchRanges& r) { return {-r.inertia, r.inertia}; }
std::pair<double, double> tau_range(const MismatchRanges& r) { return {r.tau_lo, r.tau_hi}; }
void set_motor_tau(Config& c, double tau) { c.vehicle.motor_tau = tau; }

void check_fraction(double f, const char* option) {
  if (!(f >= 0.0 && f < 1.0))
    throw ConfigError(std::string(option) + ": must be in [0, 1) (a relative half-width), got " +
                      format_number(f));
}

}  // namespace

const std::vector<MismatchDimension>& mismatch_dimensions() {
  static const std::vector<MismatchDimension> rows{
      {"vehicle.mass", "--mass-mismatch", "relative deviation d: vehicle.mass = model.mass (1 + d)", mass_range,
       scale_true_value<&VehicleParams::mass, &ModelOverrides::mass>},
      {"vehicle.Jx", "--inertia-mismatch", "relative deviation d: vehicle.Jx = model.Jx (1 + d)", inertia_range,
       scale_true_value<&VehicleParams::Jx, &ModelOverrides::Jx>},
      {"vehicle.Jy", "--inertia-mismatch", "relative deviation d: vehicle.Jy = model.Jy (1 + d)", inertia_range,
       scale_true_value<&VehicleParams::Jy, &ModelOverrides::Jy>},
      {"vehicle.Jz", "--inertia-mismatch", "relative deviation d: vehicle.Jz = model.Jz (1 + d)", inertia_range,
       scale_true_value<&VehicleParams::Jz, &ModelOverrides::Jz>},
      {"vehicle.motor_tau", "--motor-tau-range", "the time constant (s); rotors plant only", tau_range,
       set_motor_tau},
      // Wind and sensor noise go here, at the end: the draws of the rows above stay as they are.
  };
  return rows;
}

void check_robust_options(const RobustOptions& o) {
  if (o.mismatches > kMaxMismatches)
    throw ConfigError("--robust: at most " + std::to_string(kMaxMismatches) + " mismatches, got " +
                      std::to_string(o.mismatches));
  if (!(o.quantile > 0.0 && o.quantile <= 1.0))
    throw ConfigError("--robust-quantile: must be in (0, 1] (1 = the worst case), got " +
                      format_number(o.quantile));
  check_fraction(o.ranges.mass, "--mass-mismatch");
  check_fraction(o.ranges.inertia, "--inertia-mismatch");
  const auto& r = o.ranges;
  if (!(r.tau_lo >= 0.0 && r.tau_lo <= r.tau_hi && std::isfinite(r.tau_hi)))
    throw ConfigError("--motor-tau-range: need 0 <= LO <= HI (s), got '" + format_number(r.tau_lo) + ":" +
                      format_number(r.tau_hi) + "'");
}

std::vector<Mismatch> draw_mismatches(const MismatchRanges& r, std::uint64_t seed, std::size_t count,
                                      std::uint64_t offset) {
  std::vector<Mismatch> set;
  for (std::size_t k = 0; k < count; ++k) {
    Mismatch m{k, derive_seed(seed, offset + k), {}};
    Rng rng(m.seed);
    for (const auto& d : mismatch_dimensions()) {
      const auto [lo, hi] = d.range(r);
      m.values.push_back(rng.uniform(lo, hi));
    }
    set.push_back(std::move(m));
  }
  return set;
}

void apply_mismatch(const Mismatch& m, Config& c) {
  const auto& rows = mismatch_dimensions();
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].apply(c, m.values.at(i));
}

std::size_t quantile_index(const std::vector<double>& values, double q) {
  if (values.empty() || !(q > 0.0 && q <= 1.0))
    throw std::invalid_argument("quantile_index: no values, or q outside (0, 1]");
  // An undefined objective (NaN) ranks as the worst: sorting needs an order, and it is no better.
  std::vector<double> v = values;
  for (double& x : v)
    if (std::isnan(x)) x = std::numeric_limits<double>::infinity();
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  const double at = sorted[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
  return static_cast<std::size_t>(std::find(v.begin(), v.end(), at) - v.begin());
}

namespace {

std::vector<FlightResult> block(const std::vector<FlightResult>& flights, std::size_t blocks, std::size_t k) {
  if (blocks == 0 || flights.size() % blocks != 0)
    throw std::invalid_argument("aggregate_robust: the flights do not split into equal blocks");
  const std::size_t m = flights.size() / blocks;
  return {flights.begin() + static_cast<std::ptrdiff_t>(k * m),
          flights.begin() + static_cast<std::ptrdiff_t>((k + 1) * m)};
}

}  // namespace

std::vector<double> block_objectives(const std::vector<FlightResult>& flights, std::size_t blocks,
                                     const ObjectiveSpec& o, double w_min) {
  std::vector<double> j;
  for (std::size_t k = 0; k < blocks; ++k)
    j.push_back(aggregate({}, block(flights, blocks, k), o, w_min).objective);
  return j;
}

Evaluation aggregate_robust(std::vector<double> x, std::vector<FlightResult> flights, std::size_t blocks,
                            const ObjectiveSpec& o, double q, double w_min,
                            std::optional<double> effort_bound) {
  const std::size_t k = quantile_index(block_objectives(flights, blocks, o, w_min), q);
  const Evaluation b = aggregate({}, block(flights, blocks, k), o, w_min);
  Evaluation e = aggregate(std::move(x), std::move(flights), o, w_min, effort_bound);
  e.objective = b.objective;
  e.time_term = b.time_term;
  e.effort_term = b.effort_term;
  e.time_agg = b.time_agg;
  e.effort_agg = b.effort_agg;
  if (effort_bound) e.c.back() = e.effort_agg - *effort_bound;
  return e;
}

}  // namespace varp::studies
