#include "awquad/linear/loop_model.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "awquad/actuation/mixer.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/random.hpp"

namespace awquad::linear {

namespace {
constexpr int kLoopPlant = 9;  // v, theta, omega
}  // namespace

LoopModel cascade_loop(const model::VehicleParams& vp, const CascadeGains& gains, const Trim& trim,
                       double dt_s) {
  require_greater("cascade_loop dt", dt_s, 0.0);
  if (!trim.inside_rotor_box)
    throw InputError(
        fmt::format("cascade_loop: the trim needs rotor squared speeds {} outside "
                    "[0, w_max^2]: no loop model about it",
                    format_value(trim.s_rad2_s2.maxCoeff())));
  LoopModel L;
  L.vehicle = vp;
  L.gains = gains;
  L.trim = trim;
  L.dt_s = dt_s;
  L.plant = linearise_plant(vp, trim);
  L.controller = linearise_cascade(vp, gains, trim, dt_s);
  // The plant without the position (v, theta, omega depend on no position).
  StateSpace p9;
  p9.A = L.plant.A.bottomRightCorner(kLoopPlant, kLoopPlant);
  p9.B = L.plant.B.bottomRows(kLoopPlant);
  const StateSpace pd = discretise_zoh(p9, dt_s);
  const Eigen::MatrixXd Dc = L.controller.Dc.rightCols(kLoopPlant);
  const Eigen::MatrixXd Bc = L.controller.Bc.rightCols(kLoopPlant);
  const int n = kLoopStates;
  L.A = Eigen::MatrixXd::Zero(n, n);
  L.A.topLeftCorner(kLoopPlant, kLoopPlant) = pd.A + pd.B * Dc;
  L.A.topRightCorner(kLoopPlant, kCascadeStates) = pd.B * L.controller.Cc;
  L.A.bottomLeftCorner(kCascadeStates, kLoopPlant) = Bc;
  L.A.bottomRightCorner(kCascadeStates, kCascadeStates) = L.controller.Ac;
  L.B_psi = Eigen::MatrixXd::Zero(n, 4);
  L.B_psi.topRows(kLoopPlant) = -pd.B;
  L.K.resize(4, n);
  L.K << Dc, L.controller.Cc;
  L.R_aw = Eigen::MatrixXd::Zero(n, 6);
  L.R_aw.block(kLoopPlant + kIv, 0, 6, 6) = Eigen::MatrixXd::Identity(6, 6);
  const actuation::Mixer mixer(vp);
  L.s_lower = -trim.s_rad2_s2;
  L.s_upper = (Vec4::Constant(mixer.s_max()) - trim.s_rad2_s2);
  L.scale.resize(n);
  L.scale << Eigen::VectorXd::Constant(3, 1.0), Eigen::VectorXd::Constant(3, 0.2),
      Eigen::VectorXd::Constant(3, 1.0), Eigen::VectorXd::Constant(3, 1.0),
      Eigen::VectorXd::Constant(3, 5.0), Eigen::VectorXd::Constant(3, 1.0);
  L.validity.resize(n);
  L.validity << Eigen::VectorXd::Constant(3, 2.0), Eigen::VectorXd::Constant(3, 0.3),
      Eigen::VectorXd::Constant(3, 2.0), Eigen::VectorXd::Constant(3, 2.0),
      Eigen::VectorXd::Constant(3, 20.0), Eigen::VectorXd::Constant(3, 2.0);
  L.states = {"v_W.x",     "v_W.y",     "v_W.z",     "theta_B.x", "theta_B.y", "theta_B.z",
              "omega_B.x", "omega_B.y", "omega_B.z", "I_v.x",     "I_v.y",     "I_v.z",
              "I_r.x",     "I_r.y",     "I_r.z",     "e_last.x",  "e_last.y",  "e_last.z"};
  return L;
}

namespace {
Eigen::VectorXd deadzone(const LoopModel& L, const Eigen::VectorXd& ds, bool& saturated) {
  Eigen::VectorXd psi(ds.size());
  for (Eigen::Index i = 0; i < ds.size(); ++i) {
    const double c = std::clamp(ds[i], L.s_lower[i], L.s_upper[i]);
    psi[i] = ds[i] - c;
    if (psi[i] != 0.0) saturated = true;
  }
  return psi;
}
Eigen::MatrixXd aw_matrix(const LoopModel& L, const Eigen::MatrixXd& E) {
  Eigen::MatrixXd B = L.B_psi;
  if (E.size() > 0) {
    AWQUAD_ASSERT(E.rows() == L.R_aw.cols() && E.cols() == 4, "anti-windup gain is 6 x 4");
    B += L.R_aw * E;
  }
  return B;
}
}  // namespace

LoopRun simulate_linear_loop(const LoopModel& L, const Eigen::MatrixXd& E, const Eigen::MatrixXd& P,
                             const Eigen::VectorXd& x0, int steps, double level) {
  const Eigen::MatrixXd B = aw_matrix(L, E);
  LoopRun r;
  Eigen::VectorXd x = x0;
  double V = x.dot(P * x);
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd psi = deadzone(L, L.K * x, r.saturated);
    x = L.A * x + B * psi;
    const double Vn = x.dot(P * x);
    if (Vn > V * (1.0 + 1e-12) + 1e-300) r.monotone = false;
    V = Vn;
    if (!std::isfinite(V)) break;
  }
  r.final_level = V;
  r.converged = std::isfinite(V) && V <= level;
  return r;
}

LoopRun simulate_nonlinear_loop(const LoopModel& L, const Eigen::MatrixXd& E,
                                const Eigen::MatrixXd& P, const Eigen::VectorXd& x0, int steps,
                                double level) {
  const actuation::Mixer mixer(L.vehicle);
  Eigen::VectorXd dx12 = Eigen::VectorXd::Zero(kPlantStates);
  dx12.tail(kLoopPlant) = x0.head(kLoopPlant);
  model::RigidBodyState x = state_from_deviation(L.trim, dx12);
  CascadeState c;
  c.vel_i_W = L.controller.vel_i_trim_W + x0.segment<3>(kLoopPlant + kIv);
  c.rate_i_B = x0.segment<3>(kLoopPlant + kIr);
  c.e_rate_last_B = x0.segment<3>(kLoopPlant + kElast);
  c.have_last = true;
  model::PlantInput in;
  in.wind_velocity_W = L.trim.wind_W;
  if (L.trim.drag) in.drag = &*L.trim.drag;
  LoopRun r;
  Eigen::VectorXd xl(kLoopStates);
  double V = 0.0;
  for (int k = 0; k <= steps; ++k) {
    // The loop state of this step (before the controller updates its own).
    const Eigen::VectorXd d = deviation_from_state(L.trim, x);
    xl << d.tail(kLoopPlant), c.vel_i_W - L.controller.vel_i_trim_W, c.rate_i_B, c.e_rate_last_B;
    V = xl.dot(P * xl);
    if (!std::isfinite(V) || k == steps) break;
    CascadeState probe = c;
    const Vec4 u = cascade_step_nonlinear(L.vehicle, L.gains, L.dt_s, true, probe, x, L.trim.v_W);
    const Vec4 s_cmd = mixer.M_inv() * u;
    RotorVec s_cmd_all = RotorVec::Zero();  // the mixer's N-rotor form (N = 4 here)
    s_cmd_all.head<4>() = s_cmd;
    const Vec4 s_app = mixer.clip(s_cmd_all).head<4>();
    const Eigen::VectorXd psi = s_cmd - s_app;
    if (!psi.isZero(0.0)) r.saturated = true;
    Eigen::VectorXd aw = Eigen::VectorXd::Zero(6);
    if (E.size() > 0) aw = E * psi;
    cascade_step_nonlinear(L.vehicle, L.gains, L.dt_s, true, c, x, L.trim.v_W, aw.head<3>(),
                           aw.tail<3>());
    const Vec4 u_app = mixer.M() * s_app;
    in.thrust_N = u_app[0];
    in.tau_B = u_app.tail<3>();
    x = model::rk4_step(L.vehicle, x, in, L.dt_s);
  }
  r.final_level = V;
  r.converged = std::isfinite(V) && V <= level;
  return r;
}

Eigen::VectorXd sample_in_ellipsoid(const Eigen::MatrixXd& P, double level, std::uint64_t seed) {
  const Eigen::Index n = P.rows();
  std::mt19937_64 rng(seed);
  Eigen::VectorXd z(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    // Box-Muller from the engine's own bits (portable across standard libraries).
    const double u1 = 1.0 - uniform01(rng), u2 = uniform01(rng);
    z[i] = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  const double radius = std::pow(uniform01(rng), 1.0 / static_cast<double>(n));
  z *= radius / z.norm();
  // x'Px = level z'z with x = sqrt(level) L^-T z, P = L L^T.
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  AWQUAD_ASSERT(llt.info() == Eigen::Success, "sample_in_ellipsoid: P must be positive definite");
  return std::sqrt(level) * llt.matrixU().solve(z);
}

}  // namespace awquad::linear
