#include "awquad/linear/cascade_model.hpp"

#include <algorithm>
#include <cmath>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/cascaded.hpp"
#include "awquad/math/error.hpp"

namespace awquad::linear {

CascadeGains CascadeGains::from_params(const PartParams& p) {
  CascadeGains g;
  g.kp_vel = p.get("kp_vel");
  g.ki_vel = p.get("ki_vel");
  g.tilt_max_deg = p.get("tilt_max_deg");
  g.thrust_limit = p.get("thrust_limit");
  g.kp_att = p.get("kp_att");
  g.rate_max = p.get("rate_max");
  g.kp_rate = p.get("kp_rate");
  g.ki_rate = p.get("ki_rate");
  g.kd_rate = p.get("kd_rate");
  return g;
}

CascadeGains CascadeGains::defaults() {
  return from_params(PartParams::resolve(control::cascaded_schema(), {}, "controller.params",
                                         control::kCascadedControllerKind));
}

namespace {
/// d theta_d / d b3 of the desired attitude of attitude_from_b3() at R_d (body components of
/// R_d^T dR_d): theta_x = b3 . db2, theta_y = b1 . db3, theta_z = b2 . db1.
Mat3 desired_attitude_jacobian(const Mat3& R_d) {
  const Vec3 b1 = R_d.col(0), b2 = R_d.col(1), b3 = R_d.col(2);
  const Vec3 e1 = Vec3::UnitX();
  const double n = b3.cross(e1).norm();
  const Mat3 B2 = -(Mat3::Identity() - b2 * b2.transpose()) * skew(e1) / n;  // db2/db3
  const Mat3 B1 = -skew(b3) * B2 + skew(b2);                                 // db1/db3
  Mat3 J;
  J.row(0) = b3.transpose() * B2;
  J.row(1) = b1.transpose();
  J.row(2) = b2.transpose() * B1;
  return J;
}
}  // namespace

CascadeLinear linearise_cascade(const model::VehicleParams& vp, const CascadeGains& g,
                                const Trim& trim, double dt_s) {
  require_greater("linearise_cascade dt", dt_s, 0.0);
  const actuation::Mixer mixer(vp);
  const double m = vp.mass_kg;
  const Vec3 f0 = trim.R_WB.col(2) * (trim.thrust_N / m);
  const Vec3 b3 = trim.R_WB.col(2);
  const Mat3 I3 = Mat3::Identity();
  using Mat = Eigen::MatrixXd;
  const int np = kPlantStates, nc = kCascadeStates;
  // Each signal as [d/d plant (3 x 12) | d/d controller (3 x 9)].
  auto zero = [&] { return Mat(Mat::Zero(3, np + nc)); };
  Mat e_v = zero();
  e_v.block(0, kV, 3, 3) = -I3;
  Mat a_c = g.kp_vel * e_v;
  a_c.block(0, np + kIv, 3, 3) += I3;
  const Mat df = -a_c;
  const Mat dT = m * b3.transpose() * df;  // 1 x (np + nc)
  const Mat db3 = (I3 - b3 * b3.transpose()) * df / f0.norm();
  const Mat theta_d = desired_attitude_jacobian(trim.R_WB) * db3;
  Mat e_r = g.kp_att * theta_d;
  e_r.block(0, kTheta, 3, 3) -= g.kp_att * I3;
  e_r.block(0, kOmega, 3, 3) -= I3;
  Mat alpha = (g.kp_rate + g.kd_rate / dt_s) * e_r;
  alpha.block(0, np + kIr, 3, 3) += I3;
  alpha.block(0, np + kElast, 3, 3) -= (g.kd_rate / dt_s) * I3;
  Mat du(4, np + nc);
  du.row(0) = dT;
  du.bottomRows(3) = vp.inertia_diag.asDiagonal() * alpha;
  const Mat ds = mixer.M_inv() * du;
  Mat next = Mat::Zero(nc, np + nc);
  next.block(kIv, 0, 3, np + nc) = dt_s * g.ki_vel * e_v;
  next.block(kIv, np + kIv, 3, 3) += I3;
  next.block(kIr, 0, 3, np + nc) = dt_s * g.ki_rate * e_r;
  next.block(kIr, np + kIr, 3, 3) += I3;
  next.block(kElast, 0, 3, np + nc) = e_r;
  CascadeLinear c;
  c.Ac = next.rightCols(nc);
  c.Bc = next.leftCols(np);
  c.Cc = ds.rightCols(nc);
  c.Dc = ds.leftCols(np);
  c.dt_s = dt_s;
  c.vel_i_trim_W = Vec3(0.0, 0.0, vp.gravity) - f0;
  return c;
}

Vec4 cascade_step_nonlinear(const model::VehicleParams& vp, const CascadeGains& g, double dt_s,
                            bool saturation, CascadeState& st, const model::RigidBodyState& x,
                            const Vec3& vel_c_W, const Vec3& aw_vel, const Vec3& aw_rate) {
  // The operations of CascadedController::step and commit (scheme none), on this state.
  const Mat3 R = x.R_WB();
  const Vec3 e_v = vel_c_W - x.v_W;
  const Vec3 a_c = g.kp_vel * e_v + st.vel_i_W;
  const Vec3 f_lim =
      control::specific_force_limited(a_c, vp.gravity, g.tilt_max_deg * M_PI / 180.0, 0.2);
  const double T_unl = vp.mass_kg * f_lim.dot(R.col(2));
  const double T_max = g.thrust_limit * vp.thrust_max();
  const double T = saturation ? std::clamp(T_unl, 0.0, T_max) : T_unl;
  const Vec3 omega_d = control::attitude_rate_command(R, f_lim.normalized(), g.kp_att, g.rate_max);
  const Vec3 e_r = omega_d - x.omega_B;
  const Vec3 d = st.have_last ? Vec3((e_r - st.e_rate_last_B) / dt_s) : Vec3::Zero();
  const Vec3 alpha = g.kp_rate * e_r + st.rate_i_B + g.kd_rate * d;
  const Vec3 tau = vp.inertia_diag.cwiseProduct(alpha) +
                   x.omega_B.cross(vp.inertia_diag.cwiseProduct(x.omega_B));
  st.e_rate_last_B = e_r;
  st.have_last = true;
  st.vel_i_W = st.vel_i_W + dt_s * (g.ki_vel * e_v) + aw_vel;
  st.rate_i_B = st.rate_i_B + dt_s * (g.ki_rate * e_r) + aw_rate;
  Vec4 u;
  u << T, tau;
  return u;
}

}  // namespace awquad::linear
