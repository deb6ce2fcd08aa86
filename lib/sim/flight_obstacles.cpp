#include "varp/sim/flight_obstacles.hpp"

#include <cmath>
#include <string>

#include "varp/control/hover_push.hpp"
#include "varp/model/random.hpp"
#include "varp/sim/number_text.hpp"

namespace varp {

namespace {

/// Every point of `points` has clearance > 0 and >= keep_out_m from sphere s.
bool leaves_clear(const Sphere& s, double body_radius_m, const std::vector<Vec3>& points, double keep_out_m) {
  for (const Vec3& p : points) {
    const double s_m = clearance(s, body_radius_m, p);
    if (!(s_m > 0.0 && s_m >= keep_out_m)) return false;
  }
  return true;
}

/// s leaves a surface gap of at least gap_m to every sphere of `placed` (always, for gap_m = 0).
bool apart(const Sphere& s, const std::vector<Sphere>& placed, double gap_m) {
  if (!(gap_m > 0.0)) return true;
  for (const Sphere& o : placed)
    if ((s.c_W - o.c_W).norm() - s.radius_m - o.radius_m < gap_m) return false;
  return true;
}

}  // namespace

RandomObstacles draw_random_obstacles(const RandomObstacleSpec& spec, std::uint64_t seed) {
  RandomObstacles out;
  if (spec.count <= 0) return out;
  Rng rng(seed);
  const Vec3 d = spec.b_W - spec.a_W;
  const Vec3 e = d.normalized();
  // An orthonormal pair (p1, p2) perpendicular to e: cross e with the axis it is least aligned with.
  Eigen::Index k = 0;
  e.cwiseAbs().minCoeff(&k);
  const Vec3 p1 = e.cross(Vec3::Unit(k)).normalized();
  const Vec3 p2 = e.cross(p1);
  out.spheres.reserve(static_cast<std::size_t>(spec.count));
  for (int i = 0; i < spec.count; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < kRandomObstacleAttempts && !placed; ++attempt) {
      const double u = rng.uniform(0.2, 0.8);
      const double r = spec.spread_m * std::sqrt(rng.uniform());
      const double phi = rng.uniform(0.0, 2.0 * so3::kPi);
      const double radius = rng.uniform(spec.radius_min_m, spec.radius_max_m);
      const Sphere s{spec.a_W + u * d + r * (std::cos(phi) * p1 + std::sin(phi) * p2), radius, spec.Cr, spec.lr_m};
      placed = leaves_clear(s, spec.body_radius_m, spec.keep_out_W, spec.start_keep_out_m) &&
               leaves_clear(s, spec.body_radius_m, spec.targets_W, spec.target_keep_out_m) &&
               apart(s, out.spheres, spec.separation_m);
      if (placed) out.spheres.push_back(s);
    }
    if (!placed) {
      out.failed = i;
      return out;
    }
  }
  return out;
}

double random_keep_out_m(const Config& cfg) {
  const ObstacleOptions& o = cfg.obstacles;
  if (o.random_keep_out) return *o.random_keep_out;
  // rad/s^2 of all spheres: the hover analyses' limit (hover_push.hpp), arrive_tol / 2
  const double push_allowed = cfg.gains.C2 * kHoverPushFraction * cfg.sim.arrive_tol;
  const double push_all_at_contact = o.random_count * o.Cr;            // N Cr exp(-0 / lr)
  if (!(push_all_at_contact > push_allowed)) return 0.0;
  return o.lr * std::log(push_all_at_contact / push_allowed);  // N Cr exp(-k/lr) = push_allowed
}

RandomObstacleSpec random_obstacle_spec(const Config& cfg) {
  const ObstacleOptions& o = cfg.obstacles;
  RandomObstacleSpec s;
  s.count = o.random_count;
  s.a_W = cfg.init.q;
  s.b_W = cfg.target.q;
  s.radius_min_m = o.random_radius_min;
  s.radius_max_m = o.random_radius_max;
  s.spread_m = o.random_spread;
  s.Cr = o.Cr;
  s.lr_m = o.lr;
  s.body_radius_m = cfg.vehicle.body_radius;
  s.keep_out_W.push_back(cfg.init.q);
  s.targets_W.push_back(cfg.target.q);
  for (const Vec3& p : cfg.target.list) s.targets_W.push_back(p);
  s.target_keep_out_m = random_keep_out_m(cfg);
  s.start_keep_out_m = o.random_start_keep_out;
  s.separation_m = o.random_separation;
  return s;
}

std::vector<Sphere> flight_obstacles(const Config& cfg) {
  std::vector<Sphere> all = cfg.obstacles.resolved();
  if (cfg.obstacles.random_count <= 0) return all;
  // No segment (the drone starts at its target: the bare defaults a study starts from): no
  // random sphere, rather than a refusal of every study whose base is the defaults.
  if (!((cfg.target.q - cfg.init.q).norm() > 0.0)) return all;
  const RandomObstacles r = draw_random_obstacles(random_obstacle_spec(cfg), derive_seed(cfg.sim.seed, 5));
  if (r.failed)
    throw ConfigError("--obstacles.random_count: random sphere " + std::to_string(*r.failed + 1) + " of " +
                      std::to_string(cfg.obstacles.random_count) + " found no place in " +
                      std::to_string(kRandomObstacleAttempts) +
                      " draws that leaves the start a clearance of at least obstacles.random_start_keep_out = " +
                      format_number(cfg.obstacles.random_start_keep_out) +
                      " m and every target at least obstacles.random_keep_out = " +
                      format_number(random_keep_out_m(cfg)) + " m (with vehicle.body_radius = " +
                      format_number(cfg.vehicle.body_radius) +
                      " m), and a gap of obstacles.random_separation = " + format_number(cfg.obstacles.random_separation) +
                      " m to the spheres before it; lower --obstacles.random_radius_max, --obstacles.random_keep_out, "
                      "--obstacles.random_start_keep_out or --obstacles.random_separation, or raise "
                      "--obstacles.random_spread (sim.seed = " +
                      std::to_string(cfg.sim.seed) + ")");
  all.insert(all.end(), r.spheres.begin(), r.spheres.end());
  return all;
}

Config with_fixed_obstacles(const Config& cfg) {
  if (cfg.obstacles.random_count == 0) return cfg;
  Config c = cfg;
  c.obstacles.spheres.clear();
  for (const Sphere& o : flight_obstacles(cfg)) c.obstacles.spheres.push_back({o.c_W, o.radius_m, o.Cr, o.lr_m});
  c.obstacles.random_count = 0;
  return c;
}

}  // namespace varp
