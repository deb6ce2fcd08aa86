// write_stability and the summary lines (stability.hpp): hover.json, drag_sweep.csv,
// drag_crossing.json, max_dt.csv, gain_map.csv, basin.csv, floor.json, floor_grid.csv, rate.csv,
// traps.csv, traps_yaw.csv,
// config.ini, manifest.json.
#include <cmath>

#include "varp/sim/files.hpp"
#include "varp/sim/json_writer.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/system.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/stability/stability.hpp"

namespace varp::studies {

namespace {

// ---------------------------------------------------------------------------------------------
// hover.json
// ---------------------------------------------------------------------------------------------

void write_hover_header(JsonWriter& j, const StabilityResult& r) {
  const State& eq = r.hover->equilibrium;
  j.key("equilibrium").begin_object();
  j.key("R").value("I");
  j.key("W").numbers(W(eq).data(), 3);
  const Vec3 qe = q(eq);
  j.key("q").numbers(qe.data(), 3);
  j.key("v").numbers(v(eq).data(), 3);
  j.end_object();
  j.key("coordinates")
      .value("delta = (dtheta, dW, dq, dv) in R^12, R = Exp(dtheta), dtheta' = dexp^-1(dtheta) W; "
             "jacobian[i][j] = dF_i/ddelta_j");
  j.key("method").value("central finite differences");
  j.key("fd_step").value(r.options.fd_step);
  j.key("drag").numbers(r.base.vehicle.drag.data(), 3);
  j.key("gains").begin_object();
  Config tmp = r.base;
  for (const auto& p : param_table())
    if (p.section() == "gains" && p.number) j.key(p.key()).value(*p.number(tmp));
  j.end_object();
}

void write_hover_variant(JsonWriter& j, const HoverVariant& h) {
  j.begin_object();
  j.key("name").value(h.variant.name);
  j.key("law").value(h.variant.law);
  j.key("tau2_frame").value(tau2_frame_text(h.variant.tau2_frame));
  // The header's coordinates are the 12 of the quadcopter on the default (ideal) plant; a system
  // with more states (reference system, motors) or another plant says which.
  if (h.layout.dim() != 12 || h.plant != ControllerOptions{}.plant) {
    j.key("plant").value(h.plant);
    j.key("coordinates").value(h.layout.coordinates());
  }
  j.key("residual").value(h.residual);
  j.key("spectral_abscissa").value(h.spectrum.abscissa);
  j.key("stable").value(h.sign() < 0);
  if (h.sign() == 0) j.key("marginal").value(true);  // |abscissa| <= kMarginalTol
  j.key("eigenvalues").begin_array();
  for (const auto& e : h.spectrum.eigenvalues) {
    const double re_im[2] = {e.real(), e.imag()};
    j.numbers(re_im, 2);
  }
  j.end_array();
  j.key("modes").begin_array(true);
  for (const HoverMode m : h.modes) j.value(to_string(m));
  j.end_array();
  j.key("jacobian").begin_array();
  for (Eigen::Index row = 0; row < h.jacobian.rows(); ++row) {
    const Eigen::VectorXd x = h.jacobian.row(row).transpose();
    j.numbers(x.data(), static_cast<std::size_t>(x.size()));
  }
  j.end_array();
  j.end_object();
}

std::string hover_json(const StabilityResult& r) {
  JsonWriter j;
  j.begin_object();
  write_hover_header(j, r);
  j.key("variants").begin_array();
  for (const auto& h : r.hover->variants) write_hover_variant(j, h);
  j.end_array();
  j.end_object();
  return j.str();
}

// ---------------------------------------------------------------------------------------------
// drag_crossing.json
// ---------------------------------------------------------------------------------------------

/// What a variant is over the whole sweep when it has no crossing.
std::string no_crossing_text(const DragCrossing& c, const SweepRange& sweep) {
  if (c.marginal > 0)
    return std::to_string(c.marginal) + " of " + std::to_string(sweep.n) +
           " points marginal (|abscissa| <= " + format_number(kMarginalTol) +
           ": eigenvalues on the imaginary axis to finite-difference accuracy), "
           "no sign change between the others";
  return c.max_abscissa < 0.0 ? "stable over the whole sweep" : "unstable over the whole sweep";
}

void write_crossing(JsonWriter& j, const DragCrossing& c, const SweepRange& sweep) {
  j.key("found").value(c.found);
  if (c.found) {
    j.key("crossing").value(c.crossing());
    const double br[2] = {c.lo, c.hi}, ab[2] = {c.abscissa_lo, c.abscissa_hi},
                 sw[2] = {c.sweep_lo, c.sweep_hi};
    j.key("bracket").numbers(br, 2);
    j.key("abscissa_at_bracket").numbers(ab, 2);
    j.key("sweep_bracket").numbers(sw, 2);
    j.key("direction").value(ab[0] > 0.0 ? "stabilising (unstable below, stable above)"
                                          : "destabilising (stable below, unstable above)");
    j.key("sign_changes_in_sweep").value(c.sign_changes);
    return;
  }
  const double range[2] = {c.min_abscissa, c.max_abscissa};
  j.key("crossing").null();
  j.key("note").value("no crossing in the sweep: " + no_crossing_text(c, sweep));
  j.key("stable_throughout").value(c.marginal == 0 && c.max_abscissa < 0.0);
  j.key("marginal_points").value(c.marginal);
  j.key("abscissa_range").numbers(range, 2);
  j.key("sign_changes_in_sweep").value(0);
}

std::string crossing_json(const StabilityResult& r) {
  const StabilityOptions& o = r.options;
  JsonWriter j;
  j.begin_object();
  j.key("family").value("isotropic drag Gamma = gamma I (kg/s), everything else as configured");
  j.key("sweep").value(o.drag.text());
  j.key("tolerance").value(kCrossingTol);
  j.key("fd_step").value(o.fd_step);
  j.key("variants").begin_array();
  for (std::size_t i = 0; i < r.drag->crossings.size(); ++i) {
    j.begin_object();
    j.key("variant").value(o.variants[i].name);
    write_crossing(j, r.drag->crossings[i], o.drag);
    j.end_object();
  }
  j.end_array();
  j.end_object();
  return j.str();
}

// ---------------------------------------------------------------------------------------------
// floor.json
// ---------------------------------------------------------------------------------------------

void write_vec3(JsonWriter& j, const char* key, const Vec3& v) { j.key(key).numbers(v.data(), 3); }

void write_channel_best(JsonWriter& j, const char* key, const ChannelBest& b, bool horizontal) {
  j.key(key).begin_object();
  j.key("abscissa").value(b.abscissa);
  j.key("drag_floor").value(b.drag_floor);
  j.key("ratio_to_drag_floor").value(b.ratio());
  if (horizontal) {
    j.key("fastest_real_part").value(b.fast);
    j.key("C1").value(b.C1);
    j.key("mu").value(b.mu);
    j.key("C2").value(b.C2);
  } else {
    j.key("Ceta_from").value(b.Ceta);
  }
  j.end_object();
}

void write_box(JsonWriter& j, const FloorBox& b) {
  j.key("box").begin_object();
  for (const auto& [name, r] : {std::pair{"C1", b.C1}, {"mu", b.mu}, {"C2", b.C2}, {"Ceta", b.Ceta}}) {
    const double lh[2] = {r.first, r.second};
    j.key(name).numbers(lh, 2);
  }
  j.end_object();
}

std::string floor_json(const StabilityResult& r) {
  const FloorResult& f = *r.floor;
  JsonWriter j;
  j.begin_object();
  j.key("law").value("double-varp");
  j.key("model")
      .value("hover linearisation in closed form: per horizontal channel (s^2 + d s)(s^2 + mu s + C1) "
             "+ g C2, vertical s^2 + d_z s + g C_eta, d = Gamma / M (the ideal plant's loop; the grid's "
             "flights fly controller.plant)");
  write_vec3(j, "drag_floor", drag_floor_rates(r.base));
  write_vec3(j, "abscissa_at_base_gains", f.base_abscissa);
  write_box(j, f.box);
  j.key("best_over_box").begin_object();
  write_channel_best(j, "x", f.best.x, true);
  write_channel_best(j, "y", f.best.y, true);
  write_channel_best(j, "z", f.best.z, false);
  j.end_object();
  j.key("flight").begin_object();
  write_vec3(j, "delta", f.delta);
  j.key("tol").value(r.base.sim.arrive_tol);
  j.key("floor_s").value(f.flight_floor_s);
  j.key("note").value("linear estimate: ln(|delta_c| / tol) / |drag floor rate_c|, the slowest channel");
  j.key("margin").value(kFloorMargin);
  j.key("time_to_target").value(f.base_flight.time_to_target);
  j.end_object();
  j.key("planes").begin_array();
  for (const auto& p : floor_planes()) {
    j.begin_object();
    j.key("name").value(p.name);
    j.key("x").value(p.x_param);
    j.key("y").value(p.y_param);
    j.end_object();
  }
  j.end_array();
  j.key("points_per_axis").value(r.options.floor_points);
  j.end_object();
  return j.str();
}

// ---------------------------------------------------------------------------------------------
// The CSV files
// ---------------------------------------------------------------------------------------------

template <class Rows, class F>
std::string csv_document(const std::string& header, const Rows& rows, F&& line) {
  std::string s = header + "\n";
  for (const auto& row : rows) s += line(row) + "\n";
  return s;
}

std::string drag_sweep_csv(const DragResult& d) {
  return csv_document(drag_sweep_header(), d.sweep, [](const DragRow& row) { return row.to_text(); });
}

std::string max_dt_csv(const MaxDtResult& d) {
  return csv_document(max_dt_header(), d.rows, [](const MaxDtRow& row) { return row.to_text(); });
}

std::string gain_map_csv(const GainMapResult& g) {
  return csv_document("law,tau2_frame," + g.x_param + "," + g.y_param + "," + grid_flight_header(), g.rows,
                      [](const GainRow& row) { return row.csv(); });
}

std::string rate_csv(const RateResult& r) {
  return csv_document(rate_header(), r.rows, [](const RateRow& row) { return row.to_text(); });
}

std::string floor_grid_csv(const FloorResult& f) {
  return csv_document(floor_grid_header(), f.rows, [](const FloorRow& row) { return row.csv(); });
}

std::string basin_csv(const BasinResult& b) {
  return csv_document("law,tau2_frame,yaw_deg,tilt_deg,omega,success," + grid_flight_header(), b.rows,
                      [](const BasinRow& row) { return row.csv(); });
}

std::string traps_csv(const std::vector<TrapRow>& rows) {
  return csv_document(trap_header(), rows, [](const TrapRow& row) { return row.csv(); });
}

std::string traps_line(const char* what, const std::array<std::size_t, 5>& c, std::size_t n) {
  std::string s = std::string("traps ") + what + ": ";
  for (std::size_t k = 0; k < c.size(); ++k)
    s += (k ? ", " : "") + std::to_string(c[k]) + " " + to_string(static_cast<TrapOutcome>(k));
  return s + " of " + std::to_string(n);
}

/// The files of r's analyses with their contents, in order.
std::vector<std::pair<std::string, std::string>> analysis_files(const StabilityResult& r) {
  std::vector<std::pair<std::string, std::string>> f;
  if (r.hover) f.emplace_back("hover.json", hover_json(r));
  if (r.drag) {
    f.emplace_back("drag_sweep.csv", drag_sweep_csv(*r.drag));
    f.emplace_back("drag_crossing.json", crossing_json(r));
  }
  if (r.dt) f.emplace_back("max_dt.csv", max_dt_csv(*r.dt));
  if (r.gains) f.emplace_back("gain_map.csv", gain_map_csv(*r.gains));
  if (r.basin) f.emplace_back("basin.csv", basin_csv(*r.basin));
  if (r.floor) {
    f.emplace_back("floor.json", floor_json(r));
    f.emplace_back("floor_grid.csv", floor_grid_csv(*r.floor));
  }
  if (r.rate) f.emplace_back("rate.csv", rate_csv(*r.rate));
  if (r.traps) {
    f.emplace_back("traps.csv", traps_csv(r.traps->grid));
    f.emplace_back("traps_yaw.csv", traps_csv(r.traps->yaw));
  }
  return f;
}

// ---------------------------------------------------------------------------------------------
// Summary lines
// ---------------------------------------------------------------------------------------------

std::string hover_line(const HoverVariant& h) {
  return "hover " + h.variant.name + ": spectral abscissa " + text_number(h.spectrum.abscissa) + " (" +
         (h.modes.empty() ? "" : to_string(h.modes.front())) + " mode" + (h.sign() == 0 ? ", marginal" : "") +
         ")";
}

std::string crossing_line(const std::string& variant, const DragCrossing& c, const SweepRange& sweep) {
  if (c.found) return "drag crossing " + variant + ": gamma = " + text_number(c.crossing()) + " kg/s";
  return "drag crossing " + variant + ": none in the sweep " + sweep.text() + " (" +
         no_crossing_text(c, sweep) + "; spectral abscissa in [" + text_number(c.min_abscissa) + ", " +
         text_number(c.max_abscissa) + "])";
}

std::string max_dt_line(const MaxDtRow& row) {
  const auto cell = [&](const std::optional<double>& x) {
    return row.adaptive ? std::string("n/a (adaptive)") : x ? format_number(*x) : std::string();
  };
  if (row.adaptive) return "max dt " + row.scheme + ": [" + cell(row.stable) + ", " + cell(row.unstable) + "]";
  const std::string predicted = row.predicted ? format_number(*row.predicted) + " s" : "none";
  std::string s = "max dt " + row.scheme + ": [" + cell(row.stable) + ", " + cell(row.unstable) + "] s, predicted " +
                  predicted;
  if (!row.predicted_note.empty()) s += " (" + row.predicted_note + ")";
  return s;
}

std::string floor_line(const FloorResult& f) {
  const auto rate = [](const ChannelBest& b) {
    return text_number(b.abscissa) + " 1/s (drag floor " + text_number(b.drag_floor) + ")";
  };
  std::string s = "floor: best slowest mode over the gain box x " + rate(f.best.x) + ", z " + rate(f.best.z) +
                  "; the base flight's settling floor " + text_number(f.flight_floor_s) + " s (linear estimate)";
  if (f.base_flight.time_to_target) s += ", flown in " + text_number(*f.base_flight.time_to_target) + " s";
  return s;
}

std::string rate_line(const RateRow& row) {
  const auto cell = [](const std::optional<double>& x) { return x ? format_number(*x) : std::string(); };
  const std::string predicted = row.predicted ? format_number(*row.predicted) + " s" : "none";
  std::string s = "control period " + row.variant + ", " + row.delay_text() + ": [" + cell(row.stable) + ", " +
                  cell(row.unstable) + "] s, predicted " + predicted;
  if (!row.note.empty()) s += " (" + row.note + ")";
  return s;
}

}  // namespace

std::vector<std::string> stability_files(const StabilityResult& r) {
  std::vector<std::string> names;
  if (r.hover) names.push_back("hover.json");
  if (r.drag) names.insert(names.end(), {"drag_sweep.csv", "drag_crossing.json"});
  if (r.dt) names.push_back("max_dt.csv");
  if (r.gains) names.push_back("gain_map.csv");
  if (r.basin) names.push_back("basin.csv");
  if (r.floor) names.insert(names.end(), {"floor.json", "floor_grid.csv"});
  if (r.rate) names.push_back("rate.csv");
  if (r.traps) names.insert(names.end(), {"traps.csv", "traps_yaw.csv"});
  names.insert(names.end(), {"config.ini", "manifest.json"});
  return names;
}

void write_stability(const StabilityResult& r, const engine::RunRecord& run,
                     const std::filesystem::path& out) {
  OutputDir dir(out);
  for (const auto& [name, text] : analysis_files(r)) write_file_atomic(dir.path() / name, text);
  engine::write_run_files(dir.path(), run, r.base, stability_files(r));
  dir.commit();
}

std::vector<std::string> stability_summary(const StabilityResult& r) {
  std::vector<std::string> lines;
  if (r.hover)
    for (const auto& h : r.hover->variants) lines.push_back(hover_line(h));
  if (r.drag)
    for (std::size_t i = 0; i < r.drag->crossings.size(); ++i)
      lines.push_back(crossing_line(r.options.variants[i].name, r.drag->crossings[i], r.options.drag));
  if (r.dt)
    for (const auto& row : r.dt->rows) lines.push_back(max_dt_line(row));
  if (r.gains)
    lines.push_back("gains: " + std::to_string(r.gains->settled) + "/" +
                    std::to_string(r.gains->rows.size()) + " grid points settle");
  if (r.basin)
    lines.push_back("basin: " + std::to_string(r.basin->successes) + "/" +
                    std::to_string(r.basin->rows.size()) + " initial conditions succeed");
  if (r.floor) lines.push_back(floor_line(*r.floor));
  if (r.rate)
    for (const auto& row : r.rate->rows) lines.push_back(rate_line(row));
  if (r.traps) {
    lines.push_back(traps_line("start grid", r.traps->grid_counts, r.traps->grid.size()));
    lines.push_back(traps_line("initial yaw", r.traps->yaw_counts, r.traps->yaw.size()));
  }
  return lines;
}

}  // namespace varp::studies
