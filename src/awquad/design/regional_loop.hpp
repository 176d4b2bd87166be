#pragma once
/// @file The regional anti-windup synthesis (regional.hpp) for the quadrotor's cascaded loop
/// (linear/loop_model.hpp), and the certificate tested in simulation: points sampled in the
/// certified ellipsoid flown in the saturated linear loop (the model the certificate covers:
/// every run must converge with V non-increasing) and in the nonlinear loop (rigid body,
/// nonlinear cascade, rotor clip), and the largest scaling of the ellipsoid that still
/// converges in the nonlinear loop (how conservative the certificate is). docs/design.md.
#include <cstdint>
#include <optional>
#include <string>

#include "awquad/design/regional.hpp"
#include "awquad/linear/loop_model.hpp"

namespace awquad::design {

struct QuadrotorRegionalRequest {
  model::VehicleParams vehicle;
  linear::CascadeGains gains = linear::CascadeGains::defaults();
  std::optional<model::DragConfig> drag;  ///< for the forward-flight trim
  double speed_m_s = 0.0;                 ///< trim speed along W x; 0: hover
  double control_dt_s = 1e-3;             ///< the controller's period [s]
  bool synthesise = true;                 ///< false: certify the loop without anti-windup
};

struct QuadrotorRegionalDesign {
  linear::LoopModel loop;
  RegionalAwRequest request;
  RegionalAwResult result;
};

/// The generic request for a loop model (x in the loop's units, u = delta s, the rotor box).
RegionalAwRequest regional_request(const linear::LoopModel& loop, bool synthesise);

/// Trim, loop model, synthesis. Invalid input (a trim outside the rotor box, a bad period)
/// gives result.status InvalidInput with the message; never throws InputError.
QuadrotorRegionalDesign design_quadrotor_regional(const QuadrotorRegionalRequest& request);

/// The certificate flown from sampled initial conditions.
struct RegionSimulation {
  int points = 0;
  int linear_converged = 0;     ///< saturated linear loop: V below 1e-4 at the end
  int linear_monotone = 0;      ///< saturated linear loop: V non-increasing at every step
  int nonlinear_converged = 0;  ///< nonlinear loop
  int saturated = 0;            ///< runs (nonlinear) in which some rotor hit the box
  double seconds = 0.0;
};

/// `points` initial conditions uniform in {x'Px <= level} (seeded), each flown for horizon_s
/// (0: at least 15 s, and long enough for the unsaturated loop's slowest mode to shrink V by
/// 1e-6).
RegionSimulation simulate_region(const QuadrotorRegionalDesign& design, int points,
                                 std::uint64_t seed, double horizon_s = 0.0, double level = 1.0);

/// The largest c such that every one of `directions` seeded points on the boundary of
/// {x'Px <= c^2} converges in the nonlinear loop (bisection on [1, c_max], tol 1 %); 1 means
/// no margin beyond the certificate, c_max that the search hit its cap.
double largest_converging_scale(const QuadrotorRegionalDesign& design, int directions,
                                std::uint64_t seed, double horizon_s = 0.0, double c_max = 64.0);

/// A plain-text report of a design: the trim, the compensator E (per rotor deadzone, in the
/// integrators' units), the certificate (eta, radius, the region's extent per state) and the
/// independent check; with sim (optional) the simulation check.
std::string regional_text(const QuadrotorRegionalDesign& design,
                          const RegionSimulation* sim = nullptr);

}  // namespace awquad::design
