#include "awquad/linear/plant_model.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/cascaded.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::linear {

Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

Mat3 rotation_from_vector(const Vec3& theta) {
  const double n = theta.norm();
  if (n == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(n, theta / n).toRotationMatrix();
}

Vec3 vector_from_rotation(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Mat3 attitude_from_b3(const Vec3& b3_W) { return control::desired_attitude(b3_W); }

namespace {
Trim finish_trim(const model::VehicleParams& vp, Trim t) {
  const actuation::Mixer mixer(vp);
  // The linear models use the square mixer M of a quadrotor (eqs. 54-55) and 4 rotor inputs.
  if (mixer.rotor_count() != 4)
    throw InputError(
        "vehicle.rotors: the linear models are of a quadrotor (4 rotors); this "
        "vehicle has " +
        std::to_string(mixer.rotor_count()));
  t.s_rad2_s2 = mixer.M_inv() * Vec4(t.thrust_N, 0.0, 0.0, 0.0);
  t.inside_rotor_box =
      (t.s_rad2_s2.array() > 0.0).all() && (t.s_rad2_s2.array() < mixer.s_max()).all();
  return t;
}
}  // namespace

Trim trim_hover(const model::VehicleParams& vp) {
  vp.validate();
  Trim t;
  t.thrust_N = vp.mass_kg * vp.gravity;
  return finish_trim(vp, t);
}

Trim trim_forward(const model::VehicleParams& vp, const std::optional<model::DragConfig>& drag,
                  double speed_m_s) {
  vp.validate();
  if (!(std::isfinite(speed_m_s) && speed_m_s >= 0.0 && speed_m_s <= 100.0))
    throw InputError(
        fmt::format("trim speed = {} m/s: expected a value in [0, 100]", format_value(speed_m_s)));
  if (drag) drag->validate();
  Trim t;
  t.v_W = Vec3(speed_m_s, 0.0, 0.0);
  t.drag = drag;
  // (T/m) R e3 = g e3 + F_W(R)/m: iterate b3 = f/|f|.
  Vec3 f(0.0, 0.0, vp.gravity);
  bool converged = !drag || !drag->enabled();
  for (int it = 0; it < 200 && !converged; ++it) {
    const Mat3 R = attitude_from_b3(f.normalized());
    const Vec3 F = model::drag_force_W(*drag, R, t.v_W, t.wind_W);
    const Vec3 f_next = Vec3(0.0, 0.0, vp.gravity) + F / vp.mass_kg;
    converged = (f_next - f).norm() <= 1e-14 * vp.gravity;
    f = f_next;
  }
  if (!converged)
    throw InputError(
        fmt::format("trim_forward: no trim found at {} m/s (the drag is too large "
                    "for a level flight)",
                    format_value(speed_m_s)));
  if (!(f.z() > 0.0))
    throw InputError(fmt::format("trim_forward: at {} m/s the drag needs a tilt of 90 deg or more",
                                 format_value(speed_m_s)));
  t.R_WB = attitude_from_b3(f.normalized());
  t.thrust_N = vp.mass_kg * f.norm();
  return finish_trim(vp, t);
}

StateSpace linearise_plant(const model::VehicleParams& vp, const Trim& trim) {
  const actuation::Mixer mixer(vp);
  const double m = vp.mass_kg;
  const Mat3& R0 = trim.R_WB;
  const Vec3 e3 = Vec3::UnitZ();
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(kPlantStates, kPlantStates);
  s.B = Eigen::MatrixXd::Zero(kPlantStates, 4);
  s.A.block<3, 3>(kP, kV) = Mat3::Identity();
  // -(T/m) delta(R e3), delta(R e3) = R0 (theta x e3) = -R0 [e3]x theta
  Mat3 a_theta = (trim.thrust_N / m) * R0 * skew(e3);
  Mat3 a_v = Mat3::Zero();
  if (trim.drag && trim.drag->enabled()) {
    const Vec3 a = model::air_velocity_B(R0, trim.v_W, trim.wind_W);
    const Vec3 F_B = model::drag_force_B(*trim.drag, a);
    const Mat3 J =
        (-(trim.drag->linear_N_s_m + 2.0 * trim.drag->quadratic_N_s2_m2.cwiseProduct(a.cwiseAbs())))
            .asDiagonal();
    a_v = R0 * J * R0.transpose() / m;
    a_theta += R0 * (J * skew(a) - skew(F_B)) / m;
  }
  s.A.block<3, 3>(kV, kV) = a_v;
  s.A.block<3, 3>(kV, kTheta) = a_theta;
  s.A.block<3, 3>(kTheta, kOmega) = Mat3::Identity();
  s.B.block<3, 4>(kV, 0) = -(R0 * e3 / m) * mixer.M().row(0);
  s.B.block<3, 4>(kOmega, 0) =
      vp.inertia_diag.cwiseInverse().asDiagonal() * mixer.M().bottomRows<3>();
  s.states = {"p_W.x [m]",       "p_W.y [m]",         "p_W.z [m]",         "v_W.x [m/s]",
              "v_W.y [m/s]",     "v_W.z [m/s]",       "theta_B.x [rad]",   "theta_B.y [rad]",
              "theta_B.z [rad]", "omega_B.x [rad/s]", "omega_B.y [rad/s]", "omega_B.z [rad/s]"};
  s.inputs = {"s1 [rad^2/s^2]", "s2 [rad^2/s^2]", "s3 [rad^2/s^2]", "s4 [rad^2/s^2]"};
  s.check();
  return s;
}

model::RigidBodyState state_from_deviation(const Trim& trim, const Eigen::VectorXd& dx) {
  AWQUAD_ASSERT(dx.size() == kPlantStates, "state_from_deviation: 12 deviation states");
  model::RigidBodyState x;
  x.p_W = dx.segment<3>(kP);
  x.v_W = trim.v_W + dx.segment<3>(kV);
  x.q_WB = Quat(trim.R_WB * rotation_from_vector(dx.segment<3>(kTheta)));
  x.q_WB.normalize();
  x.omega_B = dx.segment<3>(kOmega);
  return x;
}

Eigen::VectorXd deviation_from_state(const Trim& trim, const model::RigidBodyState& x) {
  Eigen::VectorXd dx(kPlantStates);
  dx.segment<3>(kP) = x.p_W;
  dx.segment<3>(kV) = x.v_W - trim.v_W;
  dx.segment<3>(kTheta) = vector_from_rotation(trim.R_WB.transpose() * x.R_WB());
  dx.segment<3>(kOmega) = x.omega_B;
  return dx;
}

Eigen::VectorXd plant_deviation_derivative(const model::VehicleParams& vp, const Trim& trim,
                                           const Eigen::VectorXd& dx, const Vec4& ds, double h_s) {
  const actuation::Mixer mixer(vp);
  const model::RigidBodyState x = state_from_deviation(trim, dx);
  const Vec4 u = mixer.M() * (trim.s_rad2_s2 + ds);
  model::PlantInput in;
  in.thrust_N = u[0];
  in.tau_B = u.tail<3>();
  in.wind_velocity_W = trim.wind_W;
  if (trim.drag) in.drag = &*trim.drag;
  const model::RigidBodyDerivative d = model::rigid_body_derivative(vp, x, in);
  Eigen::VectorXd out(kPlantStates);
  out.segment<3>(kP) = d.p_dot_W;
  out.segment<3>(kV) = d.v_dot_W;
  // theta(t + h) - theta(t - h) over 2h along the model's quaternion rate.
  auto theta_at = [&](double h) {
    Quat q(x.q_WB.w() + h * d.q_dot[0], x.q_WB.x() + h * d.q_dot[1], x.q_WB.y() + h * d.q_dot[2],
           x.q_WB.z() + h * d.q_dot[3]);
    q.normalize();
    return vector_from_rotation(trim.R_WB.transpose() * q.toRotationMatrix());
  };
  out.segment<3>(kTheta) = (theta_at(h_s) - theta_at(-h_s)) / (2.0 * h_s);
  out.segment<3>(kOmega) = d.omega_dot_B;
  return out;
}

}  // namespace awquad::linear
