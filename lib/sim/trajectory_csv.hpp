// trajectory.csv: the recorded rows of a flight (every sim.record_every steps and the last), every
// number in shortest round-trip form.
#pragma once

#include <filesystem>
#include <string>

#include "varp/sim/files.hpp"
#include "varp/sim/flight.hpp"

namespace varp {

/// The trajectory.csv header (no newline); with_clearance: the column clearance (m) last (flights
/// with obstacles only: obstacle-free files keep their columns).
std::string trajectory_csv_header(bool with_clearance = false);

/// Writes the recorded rows of a flight as trajectory.csv (header first). R is written row-major;
/// w = body angular velocity, q, v from the state; NaN rotor speeds as "nan".
class CsvTrajectoryWriter final : public TrajectorySink {
 public:
  /// Creates the file and writes the header; throws std::runtime_error if it cannot.
  explicit CsvTrajectoryWriter(const std::filesystem::path& file, bool with_clearance = false);
  void row(const FlightSample& s) override;
  /// Flush and close; throws std::runtime_error("cannot write 'FILE': <reason>") if any write
  /// failed (a row never throws: it is called from inside the flight).
  void close();

 private:
  FileWriter f_;
  std::string line_;  // reused row buffer
  bool clearance_ = false;
};

}  // namespace varp
