#include "awquad/sim/resolve_gains.hpp"

#include <stdexcept>

namespace awquad::sim {

std::optional<design::GainDesignReport> resolve_gains(Scenario& sc) {
  if (sc.gain_design.source != GainSource::Design) return std::nullopt;
  design::GainDesignRequest req;
  req.mass_kg = sc.vehicle.mass_kg;
  req.attitude.fixed_K_omega = sc.gain_design.fixed_K_omega_attitude;
  req.thrust.fixed_K_omega = sc.gain_design.fixed_K_omega_thrust;
  req.validate();
  design::GainDesignReport rep = design::design_gains(req);
  if (rep.status != design::GainDesignReport::Status::Designed)
    throw std::runtime_error("gain design failed: " + rep.message);
  control::Gains& g = sc.controller.gains;
  g.K_omega = Vec3(rep.K_omega_i[0], rep.K_omega_i[1], rep.K_omega_i[2]);
  g.K_a = Vec3(rep.K_a_i[0], rep.K_a_i[1], rep.K_a_i[2]);
  g.K_w = rep.K_omega_z;
  g.K_abar = rep.K_abar;
  g.validate("gains (designed)");
  return rep;
}

}  // namespace awquad::sim
