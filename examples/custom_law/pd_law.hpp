// A law of our own: a PD law on SO(3) x R^3. The position loop asks for the acceleration
// a = kp (q_t - q) - kd v; the thrust is the component of F = m (a + g e_z) along the body z axis;
// the desired attitude R_d has its z axis along F and its heading towards e_x; the attitude loop
// is a PD on the Riemannian error e = Log(R_d^T R) (varp/lie/so3.hpp), with the gyroscopic term:
//   tau = J (-kR e - kW W) + W x J W.
// It meets the law contract of varp/control/law.hpp; pd_law.cpp registers it.
#pragma once

#include <string>

#include "varp/control/geometric_se3.hpp"
#include "varp/control/law.hpp"
#include "varp/lie/so3.hpp"
#include "varp/model/allocation.hpp"

struct PdLaw {
  static constexpr int kExtra = 0;              // no reference system
  static constexpr bool kNeedsUpright = false;  // the thrust F . R e_z is defined at any attitude
  varp::VehicleParams model;
  double kp = 1.0;   // (1/s^2) position stiffness: 1 rad/s natural frequency
  double kd = 1.8;   // (1/s)   position damping: damping ratio 0.9
  double kR = 16.0;  // (1/s^2) attitude stiffness: 4 rad/s
  double kW = 7.0;   // (1/s)   attitude damping: damping ratio 0.875

  varp::LawCommand command(const varp::Mat3& R, const varp::Vec3& W, const varp::Vec3& q, const varp::Vec3& v,
                           const varp::VecN<0>&, const varp::Vec3& q_t, varp::VecN<0>* = nullptr) const {
    using varp::Vec3;
    const Vec3 F = model.mass * (kp * (q_t - q) - kd * v + model.g * Vec3::UnitZ());
    const varp::Mat3 Rd = varp::se3_desired_attitude(F);  // z along F, heading towards e_x
    const Vec3 e = varp::so3::Log(Rd.transpose() * R);
    const Vec3 J = model.inertia();
    varp::LawCommand c;
    c.thrust = F.dot(R.col(2));
    c.base = varp::thrust_base(model, c.thrust);
    c.eta = c.thrust * R(2, 2) / (model.mass * model.g);
    c.tau = J.cwiseProduct(-kR * e - kW * W) + W.cross(J.cwiseProduct(W));
    return c;
  }
  varp::VecN<0> initial_extras(const varp::Vec3&) const { return {}; }
  std::string invalid_reason(const varp::VecN<0>&) const { return {}; }
};

/// Register the law as controller.law = "pd-so3" (call once, before the studies).
void register_pd_law();
