// The record of a run that every study writes beside its results: the command a user types to
// repeat it, the configuration (config.ini, accepted by --config) and manifest.json (version,
// command line, time, seed, integrator, the files written, every parameter).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/sim/summary.hpp"

namespace varp::engine {

struct RunRecord {
  std::string command;            // "simulate", "montecarlo", ...
  std::vector<std::string> argv;  // the command line that repeats the run ("varp", "montecarlo", ...)
  std::vector<std::string> config_files;  // the --config files given, in the order applied
};

/// manifest.json: tool, version, command, argv and command line, UTC time, scenario, seed,
/// integrator, the config files given (in order, [] for none), the files written and every parameter as
/// "section.key": "canonical text".
std::string manifest_json(const RunRecord& run, const Config& cfg, const std::vector<std::string>& files);

/// config.ini (to_ini(cfg)) and manifest.json into dir, each written atomically.
void write_run_files(const std::filesystem::path& dir, const RunRecord& run, const Config& cfg,
                     const std::vector<std::string>& files);

/// Fly cfg (validated by the caller) and write its files into dir (created if missing):
/// trajectory.csv, summary.json, config.ini and manifest.json. A non-ok status is not an error: the
/// files are written and the status is in the returned Summary. Throws std::runtime_error on I/O
/// failure.
Summary write_flight(const std::filesystem::path& dir, const Config& cfg, const RunRecord& run);

/// The files write_flight writes, in order.
const std::vector<std::string>& flight_files();

}  // namespace varp::engine
