#include "awquad/design/regional_loop.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "awquad/math/error.hpp"
#include "awquad/math/random.hpp"

namespace awquad::design {

RegionalAwRequest regional_request(const linear::LoopModel& loop, bool synthesise) {
  RegionalAwRequest q;
  q.A = loop.A;
  q.B_psi = loop.B_psi;
  q.K = loop.K;
  q.R = loop.R_aw;
  q.u_lower = loop.s_lower;
  q.u_upper = loop.s_upper;
  q.state_scale = loop.scale;
  q.state_bound = loop.validity;
  q.domain = TimeDomain::Discrete;
  q.synthesise = synthesise;
  return q;
}

QuadrotorRegionalDesign design_quadrotor_regional(const QuadrotorRegionalRequest& req) {
  QuadrotorRegionalDesign d;
  try {
    const linear::Trim trim = req.speed_m_s > 0.0
                                  ? linear::trim_forward(req.vehicle, req.drag, req.speed_m_s)
                                  : linear::trim_hover(req.vehicle);
    d.loop = linear::cascade_loop(req.vehicle, req.gains, trim, req.control_dt_s);
  } catch (const InputError& e) {
    d.result.status = RegionalAwResult::Status::InvalidInput;
    d.result.message = e.what();
    return d;
  }
  d.request = regional_request(d.loop, req.synthesise);
  d.result = design_regional_aw(d.request);
  return d;
}

int horizon_steps(const linear::LoopModel& loop, double horizon_s) {
  if (horizon_s > 0.0) return static_cast<int>(std::lround(horizon_s / loop.dt_s));
  // Long enough for the slowest mode of the unsaturated loop to shrink V by 1e-6.
  const double rho = loop.A.eigenvalues().cwiseAbs().maxCoeff();
  const double k = std::log(1e-6) / (2.0 * std::log(rho));
  return std::max(static_cast<int>(std::lround(15.0 / loop.dt_s)), static_cast<int>(std::ceil(k)));
}

RegionSimulation simulate_region(const QuadrotorRegionalDesign& d, int points, std::uint64_t seed,
                                 double horizon_s, double level) {
  const auto t0 = std::chrono::steady_clock::now();
  RegionSimulation s;
  const int steps = horizon_steps(d.loop, horizon_s);
  const Eigen::MatrixXd E = d.request.synthesise ? d.result.E : Eigen::MatrixXd();
  for (int i = 0; i < points; ++i) {
    const Eigen::VectorXd x0 = linear::sample_in_ellipsoid(
        d.result.P, level, item_seed(seed, static_cast<std::uint64_t>(i)));
    const linear::LoopRun lin = linear::simulate_linear_loop(d.loop, E, d.result.P, x0, steps);
    const linear::LoopRun non = linear::simulate_nonlinear_loop(d.loop, E, d.result.P, x0, steps);
    ++s.points;
    s.linear_converged += lin.converged;
    s.linear_monotone += lin.monotone;
    s.nonlinear_converged += non.converged;
    s.saturated += non.saturated;
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

double largest_converging_scale(const QuadrotorRegionalDesign& d, int directions,
                                std::uint64_t seed, double horizon_s, double c_max) {
  const int steps = horizon_steps(d.loop, horizon_s);
  const Eigen::MatrixXd E = d.request.synthesise ? d.result.E : Eigen::MatrixXd();
  std::vector<Eigen::VectorXd> boundary;
  for (int i = 0; i < directions; ++i) {
    Eigen::VectorXd x = linear::sample_in_ellipsoid(d.result.P, 1.0,
                                                    item_seed(seed, static_cast<std::uint64_t>(i)));
    boundary.push_back(x / std::sqrt(x.dot(d.result.P * x)));
  }
  auto all_converge = [&](double c) {
    for (const Eigen::VectorXd& x : boundary)
      if (!linear::simulate_nonlinear_loop(d.loop, E, d.result.P, c * x, steps, 1e-4 * c * c)
               .converged)
        return false;
    return true;
  };
  if (!all_converge(1.0)) return 1.0;
  if (all_converge(c_max)) return c_max;
  double lo = 1.0, hi = c_max;
  while (hi / lo > 1.01) {
    const double mid = std::sqrt(lo * hi);
    (all_converge(mid) ? lo : hi) = mid;
  }
  return lo;
}

std::string regional_text(const QuadrotorRegionalDesign& d, const RegionSimulation* sim) {
  const RegionalAwResult& r = d.result;
  std::string out;
  out += fmt::format("Regional anti-windup ({}), generalized sector condition on the rotor box\n",
                     d.request.synthesise ? "synthesis" : "analysis of the loop without AW");
  out += fmt::format("Status: {}\n", to_string(r.status));
  if (r.status == RegionalAwResult::Status::InvalidInput || d.loop.A.size() == 0) {
    out += "  " + r.message + "\n";
    return out;
  }
  const linear::Trim& t = d.loop.trim;
  out += fmt::format(
      "Trim: v_W = ({:.3g}, {:.3g}, {:.3g}) m/s, T0 = {:.6g} N, s0 = {:.6g} rad^2/s^2, "
      "rotor box s0 + [{:.6g}, {:.6g}]\n",
      t.v_W.x(), t.v_W.y(), t.v_W.z(), t.thrust_N, t.s_rad2_s2[0], d.loop.s_lower.minCoeff(),
      d.loop.s_upper.minCoeff());
  out += fmt::format(
      "Loop: 18 states (v, theta, omega, I_v, I_r, e_last), control period {} s, "
      "unsaturated spectral radius {:.9f}\n",
      d.loop.dt_s, d.loop.A.eigenvalues().cwiseAbs().maxCoeff());
  if (r.status != RegionalAwResult::Status::Designed) {
    out += "  " + r.message + "\n";
    return out;
  }
  if (d.request.synthesise) {
    out +=
        "Compensator: I_v+ += E_v psi, I_r+ += E_r psi, psi = s_cmd - clip(s_cmd) "
        "[rad^2/s^2] per rotor\n";
    const char* rows[6] = {"I_v.x", "I_v.y", "I_v.z", "I_r.x", "I_r.y", "I_r.z"};
    for (int i = 0; i < 6; ++i)
      out += fmt::format("  E[{}] = [{: .6e} {: .6e} {: .6e} {: .6e}]\n", rows[i], r.E(i, 0),
                         r.E(i, 1), r.E(i, 2), r.E(i, 3));
  }
  out += fmt::format(
      "Certificate: E(P) = {{x' P x <= 1}} contains the scaled ball of radius {:.6g} "
      "(eta = {:.6g}; SDP optimum {:.6g}); LMI layer: {} (at the optimum the shape and "
                     "inclusion LMIs are tight by design)\n",
      r.radius, r.eta, r.eta_optimum,
      to_string((r.certificate.found_point() ? r.certificate : r.optimum).status));
  const Eigen::MatrixXd Pinv = r.P.inverse();
  out += "  Extent of E(P) per state (sqrt of (P^-1)_ii) / scale of the ball:\n";
  for (int i = 0; i < linear::kLoopStates; ++i)
    out += fmt::format("    {:<10} {:>12.6g}  (scale {:g})\n",
                       d.loop.states[static_cast<std::size_t>(i)], std::sqrt(Pinv(i, i)),
                       d.loop.scale[i]);
  out += "Independent check (physical units, no LMI variable): " + r.check.message + "\n";
  out += fmt::format("Solve time: {:.3f} s wall, {:.3f} s CPU (SDPA {}, {} iterations)\n",
                     r.solve_seconds, r.solve_cpu_seconds, r.optimum.solver_phase,
                     r.optimum.iterations);
  if (sim)
    out += fmt::format(
        "Simulation check: {} points uniform in E(P): saturated linear loop {} "
        "converged ({} with V non-increasing at every step), nonlinear loop {} converged, {} "
        "runs saturated a rotor ({:.2f} s)\n",
        sim->points, sim->linear_converged, sim->linear_monotone, sim->nonlinear_converged,
        sim->saturated, sim->seconds);
  return out;
}

}  // namespace awquad::design
