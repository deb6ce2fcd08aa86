#include "linearize.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "flight.hpp"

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
  Config c = cfg;
  const Vec3 final_target = cfg.target.list.empty() ? cfg.target.q : cfg.target.list.back();
  c.target.q = final_target;
  c.target.list.clear();
  c.target.times.clear();
  c.target.mode = TargetMode::fixed;
  c.disturbance.impulses.clear();
  c.disturbance.random_count = 0;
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

namespace {

[[noreturn]] void no_linearisation(const std::string& law) {
  throw ConfigError("--controller.law: no hover linearisation for the control law '" + law +
                    "' (add a branch to hover_jacobian in studies/linearize.cpp)");
}

}  // namespace

Eigen::MatrixXd hover_jacobian(const Config& cfg, double h) {
  const Config c = hover_config(cfg);
  const State eq = hover_equilibrium(cfg);
  if (c.controller.law == "double-varp") {
    const DoubleVarpLoop loop = make_loop(c);
    return lie_jacobian(loop, eq, 0.0, h);
  }
  no_linearisation(c.controller.law);
}

double hover_residual(const Config& cfg) {
  const Config c = hover_config(cfg);
  const State eq = hover_equilibrium(cfg);
  if (c.controller.law == "double-varp") {
    const DoubleVarpLoop loop = make_loop(c);
    return local_field(loop, eq, 0.0, Eigen::VectorXd::Zero(12)).lpNorm<Eigen::Infinity>();
  }
  no_linearisation(c.controller.law);
}

const std::vector<ControllerVariant>& controller_variants() {
  static const std::vector<ControllerVariant> v{
      {"double-varp/world", "double-varp", Tau2Frame::world},  // eq. (67) as printed: the paper's law
      {"double-varp/body", "double-varp", Tau2Frame::body},    // frame-consistent tau_2 (NOTES.md)
  };
  return v;
}

const char* tau2_frame_text(Tau2Frame f) { return f == Tau2Frame::world ? "world" : "body"; }

}  // namespace varp
