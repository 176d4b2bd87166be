#include "awquad/design/regional_loop.hpp"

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

RegionSimulation simulate_region(const QuadrotorRegionalDesign& d, int points, std::uint64_t seed,
                                 double horizon_s, double level) {
  const auto t0 = std::chrono::steady_clock::now();
  RegionSimulation s;
  const int steps = static_cast<int>(std::lround(horizon_s / d.loop.dt_s));
  const Eigen::MatrixXd E = d.request.synthesise ? d.result.E : Eigen::MatrixXd();
  for (int i = 0; i < points; ++i) {
    const Eigen::VectorXd x0 = linear::sample_in_ellipsoid(
        d.result.P, level, item_seed(seed, static_cast<std::uint64_t>(i)));
    const linear::LoopRun lin = linear::simulate_linear_loop(d.loop, E, d.result.P, x0, steps);
    const linear::LoopRun non = linear::simulate_nonlinear_loop(d.loop, E, d.result.P, x0, steps);
    ++s.points;
    s.linear_converged += lin.converged;
    s.linear_monotone += lin.converged && lin.monotone;
    s.nonlinear_converged += non.converged;
    s.saturated += non.saturated;
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

double largest_converging_scale(const QuadrotorRegionalDesign& d, int directions,
                                std::uint64_t seed, double horizon_s, double c_max) {
  const int steps = static_cast<int>(std::lround(horizon_s / d.loop.dt_s));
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

}  // namespace awquad::design
