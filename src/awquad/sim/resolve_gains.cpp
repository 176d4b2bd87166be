#include "awquad/sim/resolve_gains.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/cascaded.hpp"

namespace awquad::sim {

std::optional<design::GainDesignReport> resolve_gains(Scenario& sc) {
  resolve_mraw_gains(sc);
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

namespace {
constexpr const char* kMrawGainKeys[] = {"mraw_k_rate_1", "mraw_k_rate_2", "mraw_k_rate_3",
                                         "mraw_k_vel"};
}  // namespace

design::MrawDesignRequest mraw_request(const Scenario& sc) {
  const PartParams p = sc.controller_params();
  const actuation::Mixer mixer(sc.vehicle);
  const control::CascadeLimits lim =
      control::cascade_limits(mixer, sc.vehicle.mass_kg, sc.vehicle.gravity, p.get("thrust_limit"));
  design::MrawDesignRequest req;
  const char* axes[] = {"rate_1", "rate_2", "rate_3"};
  for (int i = 0; i < 3; ++i)
    req.channels.push_back({axes[i], 1.0 / sc.vehicle.inertia_diag[i], lim.torque_max_Nm[i],
                            p.get("mraw_region_rate"), p.get("mraw_decay_rate")});
  req.channels.push_back({"vel", 1.0,
                          sc.vehicle.gravity * std::tan(p.get("tilt_max_deg") * M_PI / 180.0),
                          p.get("mraw_region_vel"), p.get("mraw_decay_vel")});
  return req;
}

std::optional<design::MrawDesignResult> resolve_mraw_gains(Scenario& sc) {
  if (sc.controller_choice.kind != control::kCascadedControllerKind) return std::nullopt;
  bool wanted = false;
  for (const CaseSpec& c : sc.cases) wanted |= c.antiwindup_scheme() == control::AntiWindup::Mraw;
  if (!wanted) return std::nullopt;
  const PartParams given = sc.controller_params();
  bool all_given = true;
  for (const char* k : kMrawGainKeys) all_given &= given.get(k) > 0.0;
  if (all_given) return std::nullopt;

  const design::MrawDesignRequest req = mraw_request(sc);
  std::vector<double> key;
  for (const design::MrawChannel& c : req.channels)
    key.insert(key.end(), {c.b, c.u_max, c.region, c.decay});
  static std::mutex mu;
  static std::map<std::vector<double>, design::MrawDesignResult> cache;
  design::MrawDesignResult r;
  {
    const std::lock_guard<std::mutex> lock(mu);
    if (const auto it = cache.find(key); it != cache.end()) {
      r = it->second;
    } else {
      r = design::design_mraw(req);
      if (r.status == design::MrawDesignResult::Status::Designed) cache.emplace(key, r);
    }
  }
  if (r.status != design::MrawDesignResult::Status::Designed)
    throw std::runtime_error("MRAW gain design failed: " + r.message);
  for (std::size_t i = 0; i < 4; ++i)  // a gain the scenario gives stays as given
    if (!(given.get(kMrawGainKeys[i]) > 0.0))
      sc.controller_choice.params[kMrawGainKeys[i]] = r.gain[i];
  return r;
}

design::QuadrotorRegionalRequest regional_design_request(const Scenario& sc, double speed_m_s,
                                                         bool synthesise) {
  design::QuadrotorRegionalRequest q;
  q.vehicle = sc.vehicle;
  if (sc.controller_choice.kind == control::kCascadedControllerKind)
    q.gains = linear::CascadeGains::from_params(sc.controller_params());
  if (sc.drag.enabled()) q.drag = sc.drag;
  q.speed_m_s = speed_m_s;
  q.control_dt_s = sc.simulation.control_dt();
  q.synthesise = synthesise;
  return q;
}

}  // namespace awquad::sim
