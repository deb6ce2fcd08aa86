#include "simulate.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "catalog.hpp"
#include "cli.hpp"
#include "output.hpp"
#include "params.hpp"

namespace varp {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// trajectory.csv
// ---------------------------------------------------------------------------------------------

const char* trajectory_csv_header() {
  return "t,qx,qy,qz,vx,vy,vz,R11,R12,R13,R21,R22,R23,R31,R32,R33,wx,wy,wz,eta,dist,tilt_deg,effort,"
         "tau_x,tau_y,tau_z,rpm1,rpm2,rpm3,rpm4,target_index,target_x,target_y,target_z";
}

CsvTrajectoryWriter::CsvTrajectoryWriter(const fs::path& file) : f_(file) {
  line_.reserve(512);
  f_.write(trajectory_csv_header());
  f_.write("\n");
}

void CsvTrajectoryWriter::row(const FlightSample& s) {
  std::string& l = line_;
  l.clear();
  const auto num = [&l](double x) {
    append_csv_number(l, x);
    l += ',';
  };
  const auto vec3 = [&num](const Vec3& v) {
    for (int i = 0; i < 3; ++i) num(v[i]);
  };
  num(s.t);
  vec3(q(s.x));
  vec3(v(s.x));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) num(s.x.R(r, c));
  vec3(W(s.x));
  num(s.eta);
  num(s.dist);
  num(s.tilt_deg);
  num(s.effort);
  vec3(s.tau);
  for (int i = 0; i < 4; ++i) num(s.rpm[i]);
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof buf, s.target_index);
  l.append(buf, r.ptr);
  l += ',';
  vec3(s.target);
  l.back() = '\n';
  f_.write(l);
}

void CsvTrajectoryWriter::close() { f_.close(); }

// ---------------------------------------------------------------------------------------------
// summary.json, manifest.json
// ---------------------------------------------------------------------------------------------

namespace {

void vec3_value(JsonWriter& j, const Vec3& v) { j.numbers(v.data(), 3); }

void string_or_null(JsonWriter& j, const std::string& s) {
  if (s.empty())
    j.null();
  else
    j.value(s);
}

}  // namespace

std::string summary_json(const Config& cfg, const Summary& s) {
  JsonWriter j;
  j.begin_object();
  j.key("status").value(to_string(s.status));
  j.key("reason").value(s.reason);
  j.key("t_end").value(s.t_end);
  j.key("time_to_target").value(s.time_to_target);
  j.key("first_arrival").value(s.first_arrival);
  j.key("final_distance").value(s.final_distance);
  j.key("targets_reached").value(s.targets_reached);
  j.key("max_tilt_deg").value(s.max_tilt_deg);
  j.key("peak_effort").value(s.peak_effort);
  j.key("integrated_effort").value(s.integrated_effort);
  j.key("min_rotor_speed").value(s.min_rotor_speed);
  j.key("max_rotor_speed").value(s.max_rotor_speed);
  j.key("realizable").value(s.realizable);
  j.key("unrealizable_time").value(s.unrealizable_time);
  j.key("max_hdot_torque").value(s.max_hdot_torque);
  j.key("max_orthogonality_defect").value(s.max_orthogonality_defect);
  j.key("law").value(s.law.empty() ? cfg.controller.law : s.law);
  j.key("plant").value(s.plant.empty() ? cfg.controller.plant : s.plant);
  j.key("saturation_time");
  j.numbers(s.saturation_time.data(), 4);
  j.key("max_saturation_time").value(s.max_saturation_time());
  j.key("max_torque_error").value(s.max_torque_error);
  j.key("max_thrust_error").value(s.max_thrust_error);
  j.key("met_target").value(s.met_target());
  j.key("itae").value(s.itae);
  j.key("band_violation").value(s.limits.band_violation);
  j.key("min_w2").value(s.limits.min_w2);
  j.key("min_r33").value(s.limits.min_r33);
  j.key("steps").value(s.steps);
  j.key("rhs_evals").value(s.rhs_evals);
  j.key("stats").begin_object();
  j.key("steps").value(s.stats.steps);
  j.key("rhs_evals").value(s.stats.rhs_evals);
  j.key("rejected").value(s.stats.rejected);
  j.key("projections").value(s.stats.projections);
  j.key("chart_switches").value(s.stats.chart_switches);
  j.key("t_end").value(s.stats.t_end);
  j.key("stopped").value(s.stats.stopped);
  j.end_object();
  j.key("integrator").value(s.integrator.empty() ? cfg.sim.integrator : s.integrator);
  j.key("init_rotvec");
  vec3_value(j, s.init_rotvec);
  j.key("init_omega");
  vec3_value(j, s.init_omega);
  j.key("init_v");
  vec3_value(j, s.init_v);
  j.key("scenario");
  string_or_null(j, cfg.scenario);
  j.key("version").value(VARP_VERSION);
  j.key("seed").value(cfg.sim.seed);
  j.end_object();
  return j.str();
}

std::string manifest_json(const std::string& command, const Config& cfg,
                          const std::vector<std::string>& files, const std::string& config_file) {
  JsonWriter j;
  j.begin_object();
  j.key("tool").value("varp");
  j.key("version").value(VARP_VERSION);
  j.key("command").value(command);
  j.key("argv").begin_array(true);
  for (const auto& a : cli::invocation()) j.value(a);
  j.end_array();
  j.key("command_line").value(cli::shell_join(cli::invocation()));
  j.key("created_utc").value(utc_timestamp());
  j.key("scenario");
  string_or_null(j, cfg.scenario);
  j.key("seed").value(cfg.sim.seed);
  j.key("integrator").value(cfg.sim.integrator);
  j.key("config_file");
  string_or_null(j, config_file);
  j.key("files").begin_array(true);
  for (const auto& f : files) j.value(f);
  j.end_array();
  j.key("parameters").begin_object();
  for (const auto& p : param_table()) j.key(p.name).value(p.get(cfg));
  j.end_object();
  j.end_object();
  return j.str();
}

const std::vector<std::string>& flight_files() {
  static const std::vector<std::string> files{"trajectory.csv", "summary.json", "config.ini", "manifest.json"};
  return files;
}

Summary write_flight(const fs::path& dir, const Config& cfg, const std::string& command,
                     const std::string& config_file) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory '" + dir.string() + "': " + ec.message());
  CsvTrajectoryWriter traj(dir / "trajectory.csv");
  const Summary s = run_flight(cfg, &traj);
  traj.close();
  write_file_atomic(dir / "summary.json", summary_json(cfg, s));
  write_file_atomic(dir / "config.ini", to_ini(cfg));
  write_file_atomic(dir / "manifest.json", manifest_json(command, cfg, flight_files(), config_file));
  return s;
}

// ---------------------------------------------------------------------------------------------
// Subcommands
// ---------------------------------------------------------------------------------------------

namespace {

std::string g4(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::string g4(const std::optional<double>& x) { return x ? g4(*x) + " s" : "never"; }

}  // namespace

int run_simulate(const std::vector<std::string>& args) {
  return cli::guarded("simulate", [&]() -> int {
    cli::RunCommand cmd("simulate", "--out DIR [options]",
                        "Fly one flight (controller.law on controller.plant) and write DIR/trajectory.csv, "
                        "DIR/summary.json,\nDIR/config.ini (the effective configuration, accepted by "
                        "--config) and DIR/manifest.json.\nExit status: 0 ok, 1 failure, 2 usage or "
                        "configuration error, 3 the flight stopped (diverged or\nundefined state; the "
                        "files are written).");
    if (!cmd.parse(args)) return cli::exit_ok;
    const Config& cfg = cmd.config();
    const fs::path out = cmd.require_out();
    validate(cfg);

    OutputDir dir(out);
    const auto cf = cmd.config_file();
    const Summary s = write_flight(dir.path(), cfg, "simulate", cf ? cf->string() : std::string());
    dir.commit();

    if (!cmd.quiet()) {
      std::cout << to_string(s.status) << ": t_end " << g4(s.t_end) << " s, final distance "
                << g4(s.final_distance) << " m, time to target " << g4(s.time_to_target)
                << ", max tilt " << g4(s.max_tilt_deg) << " deg, realizable "
                << (s.realizable ? "yes" : "no") << "; wrote " << dir.final_path().string() << "\n";
    }
    if (s.status != FlightStatus::ok) {
      cli::print_error("simulate", "flight stopped at t=" + g4(s.t_end) + " s: " + s.reason);
      return cli::exit_flight_stopped;
    }
    return cli::exit_ok;
  });
}

int run_scenarios(const std::vector<std::string>& args) {
  return cli::guarded("scenarios", [&]() -> int {
    namespace po = boost::program_options;
    po::options_description opts("Options");
    opts.add_options()("help,h", "print this help and exit");
    const po::parsed_options parsed = po::command_line_parser(args).options(opts).run();
    for (const auto& o : parsed.options)
      if (o.position_key != -1 && !o.value.empty())
        throw cli::UsageError("unexpected argument '" + o.value.front() + "'");
    po::variables_map vm;
    po::store(parsed, vm);
    if (vm.count("help")) {
      std::cout << "usage: varp scenarios\n\nList the scenario catalog (name, figure of the paper, "
                   "description); use a name with --scenario.\n\n"
                << opts;
      return cli::exit_ok;
    }
    std::size_t wn = 0, wf = 0;
    for (const auto& e : scenario_catalog()) {
      wn = std::max(wn, e.name.size());
      wf = std::max(wf, e.figure.size());
    }
    for (const auto& e : scenario_catalog())
      std::cout << e.name << std::string(wn - e.name.size() + 2, ' ') << e.figure
                << std::string(wf - e.figure.size() + 2, ' ') << e.description << '\n';
    return cli::exit_ok;
  });
}

}  // namespace varp
