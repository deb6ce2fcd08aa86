// `varp simulate` (one flight, with its trajectory, summary, config and manifest) and
// `varp scenarios` (the catalog), plus the writers of a flight's files, for reuse by studies.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "config.hpp"
#include "flight.hpp"
#include "output.hpp"

namespace varp {

/// `varp simulate [options]`; returns the exit code (cli.hpp).
int run_simulate(const std::vector<std::string>& args);

/// `varp scenarios`: one line per catalog entry (name, figure, description).
int run_scenarios(const std::vector<std::string>& args);

/// Fly cfg (validated by the caller) and write its files into dir (created if missing):
/// trajectory.csv, summary.json, config.ini and manifest.json (`command`, `config_file` as in
/// manifest_json). A non-ok status is not an error: the files are written and the status is in
/// the returned Summary (and summary.json). Throws std::runtime_error on I/O failure.
Summary write_flight(const std::filesystem::path& dir, const Config& cfg, const std::string& command,
                     const std::string& config_file = "");

/// The files write_flight writes, in order.
const std::vector<std::string>& flight_files();

/// The trajectory.csv header (no newline).
const char* trajectory_csv_header();

/// Writes the recorded rows of a flight as trajectory.csv (header first). R is written row-major;
/// w = body angular velocity, q, v from the state; NaN rotor speeds as "nan".
class CsvTrajectoryWriter final : public TrajectorySink {
 public:
  /// Creates the file and writes the header; throws std::runtime_error if it cannot.
  explicit CsvTrajectoryWriter(const std::filesystem::path& file);
  void row(const FlightSample& s) override;
  /// Flush and close; throws std::runtime_error("cannot write 'FILE': <reason>") if any write
  /// failed (a row never throws: it is called from inside the flight).
  void close();

 private:
  FileWriter f_;
  std::string line_;  // reused row buffer
};

/// summary.json: every Summary field (status as text, empty optionals as null) plus "scenario",
/// "version", "seed" and "integrator".
std::string summary_json(const Config& cfg, const Summary& s);

/// manifest.json: tool, version, command, argv and command line (cli::invocation()), UTC time,
/// scenario, seed, integrator, the config file given (or null), the files written and every
/// parameter as "section.key": "canonical text".
std::string manifest_json(const std::string& command, const Config& cfg,
                          const std::vector<std::string>& files,
                          const std::string& config_file = "");

}  // namespace varp
