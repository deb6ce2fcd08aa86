// write_compare (compare.hpp): compare.csv, compare.md, config.ini, manifest.json and, with
// trajectories, flights/<scenario>/<law>/.
#include <cstdio>

#include "varp/sim/files.hpp"
#include "varp/studies/compare/compare.hpp"
#include "varp/studies/engine/output_dir.hpp"

namespace varp::studies {

namespace {

std::string g4(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::string cell(const std::optional<double>& x) { return x ? g4(*x) : std::string("-"); }

std::string plant_description(const Config& c) {
  const VehicleParams& v = c.vehicle;
  std::string s = c.controller.plant;
  if (rotors_act(c.controller.plant))
    s += " (band [" + g4(v.w_min) + ", " + g4(v.w_max) + "] rad/s, " +
         (v.motor_tau > 0.0 ? "motor_tau " + g4(v.motor_tau) + " s" : std::string("instantaneous motors")) +
         ", rotor_spin " + (v.rotor_spin == RotorSpin::paper ? "paper" : "physical") + ")";
  return s;
}

std::string compare_csv(const CompareResult& r) {
  std::string csv = compare_row_header() + "\n";
  for (const auto& row : r.rows) csv += row.to_text() + "\n";
  return csv;
}

/// Whether a flight of the comparison has obstacles: the tables then show the outcomes and the
/// clearance (obstacle-free comparisons keep their tables).
bool with_obstacles(const CompareResult& r) {
  for (const auto& f : r.flights)
    if (f.cfg.obstacles.any()) return true;
  return false;
}

std::string summary_table(const CompareResult& r) {
  const bool obstacles = with_obstacles(r);
  std::string md =
      "| law | success | time to target (s) | final distance (m) | peak effort (rad/s^2) | "
      "integrated effort (rad/s) | max tilt (deg) | saturation time (s) | max torque error (N m) |";
  md += obstacles ? " collision | trapped | worst clearance (m) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n"
                  : "\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& a : r.laws) {
    md += "| " + a.law + " | " + std::to_string(a.successes) + "/" + std::to_string(a.flights) + " | " +
          cell(a.time_to_target) + " | " + cell(a.final_distance) + " | " + cell(a.peak_effort) + " | " +
          cell(a.integrated_effort) + " | " + cell(a.max_tilt_deg) + " | " + cell(a.saturation_time) + " | " +
          cell(a.max_torque_error) + " |";
    if (obstacles)
      md += " " + std::to_string(a.collisions) + "/" + std::to_string(a.flights) + " | " + std::to_string(a.trapped) +
            "/" + std::to_string(a.flights) + " | " + cell(a.min_clearance) + " |";
    md += "\n";
  }
  return md;
}

/// The flight-by-law table of compare.md: one row per flight, one column per law, cell_of(row).
template <class CellOf>
std::string flight_law_table(const CompareResult& r, CellOf&& cell_of) {
  const auto& laws = r.options.laws;
  std::string md = "| flight |";
  for (const auto& l : laws) md += " " + l + " |";
  md += "\n|---|";
  for (std::size_t l = 0; l < laws.size(); ++l) md += "---|";
  md += "\n";
  for (std::size_t k = 0; k < r.flights.size(); ++k) {
    md += "| " + r.flights[k].name + " |";
    for (std::size_t l = 0; l < laws.size(); ++l) md.append(" ").append(cell_of(r.row(l, k))).append(" |");
    md += "\n";
  }
  return md;
}

/// With obstacles: each flight's outcome and smallest clearance (m) per law, "status (clearance)".
std::string clearance_table(const CompareResult& r) {
  return flight_law_table(r, [](const CompareRow& row) {
    const std::string outcome = row.success ? std::string("success") : std::string(to_string(row.status));
    return outcome + " (" + cell(row.min_clearance) + ")";
  });
}

/// A flight's cell of the time-to-target table: a stopped flight shows its status, "-" not settled.
std::string time_cell(const CompareRow& row) {
  if (row.status != FlightStatus::ok) return to_string(row.status);
  return row.time_to_target ? g4(*row.time_to_target) : std::string("-");
}

std::string time_table(const CompareResult& r) { return flight_law_table(r, time_cell); }

void write_trajectories(const CompareResult& r, const engine::RunRecord& run,
                        const std::filesystem::path& dir) {
  const engine::RunRecord flight_run{run.command, run.argv, run.config_files};
  for (const auto& law : r.options.laws)
    for (const auto& f : r.flights) {
      if (f.random) continue;  // the random-initial-condition flights: table only
      Config c = f.cfg;
      c.controller.law = law;
      engine::write_flight(dir / "flights" / f.name / law, c, flight_run);
    }
}

}  // namespace

std::vector<std::string> compare_files(const CompareOptions& o) {
  std::vector<std::string> files{"compare.csv", "compare.md", "config.ini", "manifest.json"};
  if (o.trajectories) files.push_back("flights/");
  return files;
}

std::string compare_markdown(const CompareResult& r) {
  const std::size_t F = r.flights.size(), n_mc = r.options.montecarlo;
  std::string md = "# varp compare\n\n";
  md += "Plant: " + plant_description(r.base) + ". " + std::to_string(F) + " flights per law (" +
        std::to_string(F - n_mc) + " catalog scenarios" +
        (n_mc ? ", " + std::to_string(n_mc) + " random-initial-condition flights" : std::string()) + ").\n";
  const Success rule = compare_success_rule(r.options.plant);
  md += std::string("Success (`") + to_string(rule) + "`, docs/metrics.md): status ok and settled within "
        "sim.arrive_tol of the final target";
  const bool within_limits = rule == Success::met_target_within_limits;
  md += within_limits ? ", with realizable rotor speeds.\n" : ".\n";
  md += "Medians over every flight of the law, except time to target: over the settled flights.\n\n";
  md += summary_table(r);
  md += "\n## Time to target (s) per flight\n\n\"-\": not settled by sim.tf; a stopped flight shows "
        "its status.\n\n";
  md += time_table(r);
  if (with_obstacles(r))
    md += "\n## Outcome and smallest clearance (m) per flight\n\nThe outcome is success, or the status "
          "(ok: not a success; collision; trapped); the clearance |q - c_j| - radius_j - body_radius is the "
          "smallest over the flight, negative after a collision; \"-\": no obstacles.\n\n" +
          clearance_table(r);
  return md;
}

std::filesystem::path write_compare(const CompareResult& r, const engine::RunRecord& run,
                                    const std::filesystem::path& out) {
  OutputDir dir(out);
  if (r.options.trajectories) write_trajectories(r, run, dir.path());
  write_file_atomic(dir.path() / "compare.csv", compare_csv(r));
  write_file_atomic(dir.path() / "compare.md", compare_markdown(r));
  engine::write_run_files(dir.path(), run, r.base, compare_files(r.options));
  dir.commit();
  return dir.final_path();
}

}  // namespace varp::studies
