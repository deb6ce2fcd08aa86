#include "varp/sim/trajectory_csv.hpp"

#include <charconv>

#include "varp/sim/number_text.hpp"
#include "varp/sim/flight.hpp"

namespace varp {

namespace fs = std::filesystem;

std::string trajectory_csv_header(bool with_clearance) {
  return std::string("t,qx,qy,qz,vx,vy,vz,R11,R12,R13,R21,R22,R23,R31,R32,R33,wx,wy,wz,eta,dist,tilt_deg,effort,"
         "tau_x,tau_y,tau_z,rpm1,rpm2,rpm3,rpm4,target_index,target_x,target_y,target_z") +
         (with_clearance ? ",clearance" : "");
}

CsvTrajectoryWriter::CsvTrajectoryWriter(const fs::path& file, bool with_clearance)
    : f_(file), clearance_(with_clearance) {
  line_.reserve(512);
  f_.write(trajectory_csv_header(with_clearance));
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
  if (clearance_) num(s.clearance);
  l.back() = '\n';
  f_.write(l);
}

void CsvTrajectoryWriter::close() { f_.close(); }

}  // namespace varp
