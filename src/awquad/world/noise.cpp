#include "awquad/world/noise.hpp"

#include <algorithm>
#include <cmath>

#include "awquad/math/error.hpp"
#include "awquad/math/random.hpp"

namespace awquad::world {

void RangeNoiseConfig::validate(const std::string& prefix) const { validate_fields(*this, prefix); }

RangeNoise::RangeNoise(const RangeNoiseConfig& config) : config_(config), rng_(config.seed) {
  config_.validate();
}


void RangeNoise::apply(std::vector<Vec3>& hits_B, std::uint64_t scan_index) {
  if (!config_.enabled()) return;
  rng_.seed(item_seed(config_.seed, scan_index));
  uniform_.reset();
  normal_.reset();  // drop a cached second normal from the previous scan
  std::size_t kept = 0;
  for (std::size_t i = 0; i < hits_B.size(); ++i) {
    const bool lost = uniform_(rng_) < config_.dropout_probability;
    const double n = normal_(rng_);
    if (lost) continue;
    Vec3 h = hits_B[i];
    const double r = h.norm();
    if (r > 0.0) h *= std::max(r + config_.range_sigma_m * n, 0.0) / r;
    hits_B[kept++] = h;
  }
  hits_B.resize(kept);  // shrinking never allocates
}

void StateNoiseConfig::validate(const std::string& prefix) const { validate_fields(*this, prefix); }

StateNoise::StateNoise(const StateNoiseConfig& config) : config_(config), rng_(config.seed) {
  config_.validate();
}

Vec3 StateNoise::draw3() {
  Vec3 n;
  for (int i = 0; i < 3; ++i) n[i] = normal_(rng_);
  return n;
}

model::RigidBodyState StateNoise::measure(const model::RigidBodyState& truth) {
  model::RigidBodyState m = truth;
  if (!config_.enabled()) return m;
  m.p_W += config_.position_sigma_m * draw3();
  m.v_W += config_.velocity_sigma_m_s * draw3();
  const Vec3 rotvec_B = config_.attitude_sigma_rad * draw3();  // body-frame rotation vector [rad]
  const double angle = rotvec_B.norm();
  if (angle > 0.0) {
    m.q_WB = (truth.q_WB * Quat(Eigen::AngleAxisd(angle, rotvec_B / angle))).normalized();
  }
  m.omega_B += config_.rate_sigma_rad_s * draw3();
  return m;
}

}  // namespace awquad::world
