#include "varp/studies/engine/run_record.hpp"

#include <stdexcept>
#include <system_error>
#include <string_view>

#include "varp/sim/files.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/json_writer.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/summary_json.hpp"
#include "varp/sim/text.hpp"
#include "varp/sim/trajectory_csv.hpp"
#include "varp/version.hpp"
#include "varp/sim/flight.hpp"

namespace varp::engine {

namespace fs = std::filesystem;

namespace {
void string_or_null(JsonWriter& j, const std::string& s) {
  if (s.empty())
    j.null();
  else
    j.value(s);
}
}  // namespace

std::string manifest_json(const RunRecord& run, const Config& cfg, const std::vector<std::string>& files) {
  JsonWriter j;
  j.begin_object();
  j.key("tool").value("varp");
  j.key("version").value(VARP_VERSION);
  if (std::string_view(VARP_BUILD_KIND) != "portable") j.key("build").value(VARP_BUILD_KIND);
  j.key("command").value(run.command);
  j.key("argv").begin_array(true);
  for (const auto& a : run.argv) j.value(a);
  j.end_array();
  j.key("command_line").value(text::shell_join(run.argv));
  j.key("created_utc").value(utc_timestamp());
  j.key("scenario");
  string_or_null(j, cfg.scenario);
  j.key("seed").value(cfg.sim.seed);
  j.key("integrator").value(cfg.sim.integrator);
  j.key("config_files").begin_array(true);
  for (const auto& f : run.config_files) j.value(f);
  j.end_array();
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

Summary write_flight(const fs::path& dir, const Config& cfg, const RunRecord& run) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory '" + dir.string() + "': " + ec.message());
  CsvTrajectoryWriter traj(dir / "trajectory.csv", cfg.obstacles.any());
  const Summary s = run_flight(cfg, &traj);
  traj.close();
  write_file_atomic(dir / "summary.json", summary_json(cfg, s));
  write_file_atomic(dir / "config.ini", to_ini(cfg));
  write_file_atomic(dir / "manifest.json", manifest_json(run, cfg, flight_files()));
  return s;
}

void write_run_files(const fs::path& dir, const RunRecord& run, const Config& cfg,
                     const std::vector<std::string>& files) {
  write_file_atomic(dir / "config.ini", to_ini(cfg));
  write_file_atomic(dir / "manifest.json", manifest_json(run, cfg, files));
}

}  // namespace varp::engine
