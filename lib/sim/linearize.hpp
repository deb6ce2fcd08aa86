// Linearisation of a system on SO(3) x R^N (the System contract of integrators/concepts.hpp) at an
// equilibrium, by central finite differences in local coordinates (lie_jacobian.hpp, which
// compiles them for a loop type), and the spectrum of the result.
//
// Local coordinates at an equilibrium (R*, x*): delta = (dtheta, dx) in R^(3+N) with
//   R = R* Exp(dtheta),  x = x* + dx.
// With R^T Rdot = [[xi]] (the system's right-trivialised field), dtheta obeys
//   dtheta' = dexp^-1(dtheta) xi = J_r^-1(dtheta) xi     (so3::dexp_inv),
// so the field in local coordinates is F(delta) = (dexp^-1(dtheta) xi(delta), xdot(delta)), and
// the Jacobian is A = dF/ddelta at delta = 0, column j by (F(h e_j) - F(-h e_j)) / (2h).
// Truncation error O(h^2 |F'''|), round-off O(u |F| / h): h = 1e-5 gives ~1e-10 on the closed loop.
// For the quadcopter (State = LieState<9>) delta = (dtheta, dW, dq, dv) in R^12; a law's reference
// system and the motors of the rotors plant extend x (HoverLayout below).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <complex>
#include <string>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/model/quadcopter_state.hpp"

// The eigenvalue solver of dynamic matrices (its compute(), where the QR iterations and the
// eigenvectors are) is compiled once, in linearize.cpp: spectrum() and any other user (tests)
// call that copy instead of compiling their own, which at -O3 costs a translation unit ~15 s.
extern template Eigen::EigenSolver<Eigen::MatrixXd>& Eigen::EigenSolver<Eigen::MatrixXd>::compute(
    const Eigen::EigenBase<Eigen::MatrixXd>&, bool);

namespace varp {

/// Default finite-difference step of lie_jacobian.
inline constexpr double kJacobianStep = 1e-5;

/// Eigenvalues of a real square matrix (Eigen::EigenSolver), sorted by decreasing real part, then
/// decreasing imaginary part, the spectral abscissa max Re(lambda) and, if asked for, the
/// eigenvectors in the same order.
struct Spectrum {
  std::vector<std::complex<double>> eigenvalues;
  std::vector<Eigen::VectorXcd> eigenvectors;  // empty unless requested
  double abscissa = 0.0;
};
Spectrum spectrum(const Eigen::MatrixXd& A, bool eigenvectors = false);

// ---------------------------------------------------------------- the quadcopter at hover

/// The configuration linearised at hover: cfg with a single fixed target (its final target, the
/// point a flight settles to), no impulses (configured or random) and no wind, so that the field
/// is autonomous and hover an equilibrium; its random spheres are those of cfg's flight, fixed
/// before the target moves (with_fixed_obstacles).
Config hover_config(const Config& cfg);

/// The hover equilibrium of hover_config(cfg): R = I, W = 0, q = q_t, v = 0.
State hover_equilibrium(const Config& cfg);

/// The coordinates of the hover linearisation of cfg's system (controller.law, controller.plant,
/// vehicle.motor_tau; make_system): delta = (dtheta, dW, dq, dv, dz, dw), where dz are the
/// law's reference-system states (so3-varp-full: the error rotation vector e and W_m, 6) and dw
/// the motor speeds (rotors plant with vehicle.motor_tau > 0: 4).
struct HoverLayout {
  int reference = 0;  // law's reference-system states (Law::kExtra)
  int motors = 0;     // motor states
  int dim() const { return 12 + reference + motors; }
  /// "delta = (dtheta, dW, dq, dv[, de, dW_m][, dw]) in R^n".
  std::string coordinates() const;
};
HoverLayout hover_layout(const Config& cfg);

/// Closed-loop Jacobian (hover_layout(cfg).dim() square: 12 for the VARP laws and geometric-se3 on
/// the ideal plant and on the rotors plant without motor lag, 18 for so3-varp-full, +4 with motor
/// lag) of cfg's system (controller.law with its options, controller.plant, vehicle.motor_tau) at
/// its hover point System::hover_state (R = I, W = 0, q = q_t, v = 0, the reference
/// system at rest there, the motors at the hover speeds). For double-varp on the ideal plant the
/// system is eq. (68) exactly (IdealLoop<VarpLaw> = DoubleVarpLoop bit for bit), so the result is
/// the same matrix as lie_jacobian(make_loop(cfg), hover_equilibrium(cfg)).
/// Throws ConfigError("--controller.law: ...") / ("--controller.plant: ...") for an unknown law or
/// plant.
Eigen::MatrixXd hover_jacobian(const Config& cfg, double h = kJacobianStep);

/// |F(0)|_inf at the hover point of hover_jacobian: how far it is from an equilibrium (0 up to
/// round-off for every law on the ideal plant and on the rotors plant without model mismatch).
double hover_residual(const Config& cfg);

/// "world" | "body".
const char* tau2_frame_text(Tau2Frame f);

}  // namespace varp
