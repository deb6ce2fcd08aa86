#include "varp/sim/linearize.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <memory>

#include "varp/sim/flight.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/system.hpp"

// The one copy of the eigenvalue solver (linearize.hpp).
template Eigen::EigenSolver<Eigen::MatrixXd>& Eigen::EigenSolver<Eigen::MatrixXd>::compute(
    const Eigen::EigenBase<Eigen::MatrixXd>&, bool);

namespace varp {

Spectrum spectrum(const Eigen::MatrixXd& A, bool eigenvectors) {
  Spectrum s;
  if (A.rows() == 0) return s;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, eigenvectors);
  if (es.info() != Eigen::Success) throw std::runtime_error("eigenvalue computation did not converge");
  const Eigen::VectorXcd ev = es.eigenvalues();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(ev.size()));
  for (Eigen::Index i = 0; i < ev.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index i, Eigen::Index j) {
    if (ev[i].real() != ev[j].real()) return ev[i].real() > ev[j].real();
    return ev[i].imag() > ev[j].imag();
  });
  Eigen::MatrixXcd V;
  if (eigenvectors) V = es.eigenvectors();
  for (const Eigen::Index i : order) {
    s.eigenvalues.push_back(ev[i]);
    if (eigenvectors) s.eigenvectors.push_back(V.col(i));
  }
  s.abscissa = s.eigenvalues.front().real();
  return s;
}

Config hover_config(const Config& cfg) {
  Config c = with_fixed_obstacles(cfg);  // the flight's spheres, before the target moves
  const Vec3 final_target = cfg.target.final_target();
  c.target.q = final_target;
  c.target.list.clear();
  c.target.times.clear();
  c.target.mode = TargetMode::fixed;
  c.disturbance.impulses.clear();
  c.disturbance.random_count = 0;
  c.wind = WindOptions{};  // hover is an equilibrium of still air only
  return c;
}

State hover_equilibrium(const Config& cfg) {
  const Config c = hover_config(cfg);
  State s;
  s.R = Mat3::Identity();
  W(s) = Vec3::Zero();
  q(s) = c.target.q;
  v(s) = Vec3::Zero();
  return s;
}

std::string HoverLayout::coordinates() const {
  std::string s = "delta = (dtheta, dW, dq, dv";
  if (reference == 6) s += ", de, dW_m";  // so3-varp-full's reference system, eq. (36)
  else if (reference > 0) s += ", dz (" + std::to_string(reference) + " reference states)";
  if (motors > 0) s += ", dw (motor speeds)";
  return s + ") in R^" + std::to_string(dim());
}

HoverLayout hover_layout(const Config& cfg) {
  const std::unique_ptr<System> sys = make_system(hover_config(cfg));
  HoverLayout l;
  l.reference = sys->reference_states();
  l.motors = sys->motor_states();
  return l;
}

// Every law and plant through the law registry (make_system). double-varp on the ideal plant is
// IdealLoop<VarpLaw>, whose field is DoubleVarpLoop's (eq. 68) expression for expression, at the
// same point (the hover state is hover_equilibrium for a 9-dimensional state): the Jacobian is the
// one of make_double_varp_loop bit for bit (tests/sim/linearize_test.cpp checks it).
Eigen::MatrixXd hover_jacobian(const Config& cfg, double h) {
  const Config c = hover_config(cfg);
  const std::unique_ptr<System> sys = make_system(c);
  return sys->jacobian(sys->hover_state(c.target.q), 0.0, h);
}

double hover_residual(const Config& cfg) {
  const Config c = hover_config(cfg);
  const std::unique_ptr<System> sys = make_system(c);
  return sys->local_field(sys->hover_state(c.target.q), 0.0, Eigen::VectorXd::Zero(3 + sys->dim()))
      .lpNorm<Eigen::Infinity>();
}

const char* tau2_frame_text(Tau2Frame f) { return f == Tau2Frame::world ? "world" : "body"; }

}  // namespace varp
