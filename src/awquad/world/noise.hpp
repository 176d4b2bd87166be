#pragma once
/// @file Sensor imperfections (docs/models.md, "Noise"): range-sensor noise and dropout, and
/// measurement noise on the state the controller sees. Every generator is a std::mt19937_64
/// seeded from its config, owned by the object, so a run is reproducible and the two models
/// never share a stream.
///
/// Range sensor (applied to the hits RangeSensor::scan returns, points in B):
///   each hit h_B = r d_B (d_B unit) is lost with probability p (independent Bernoulli), else
///   reported as max(r + sigma_r n, 0) d_B, n ~ N(0, 1): Gaussian noise along the ray, the
///   usual additive range-noise model of lidar / depth-sensor simulators (e.g. the Gaussian
///   <noise> of Gazebo's ray sensor). Each scan reseeds the generator from (seed, scan index)
///   (splitmix64), so a scan's draws do not depend on how many hits earlier scans had: two
///   cases run with the same seed get the same noise on every scan that sees the same hits.
///   Draws per hit, in order: one uniform (dropout), then one normal (always drawn).
///
/// State (a noisy copy of model::RigidBodyState):
///   p_W + sigma_p n_p,  v_W + sigma_v n_v,  omega_B + sigma_omega n_omega,
///   q_WB (x) exp(sigma_att n_att / 2)  (a small rotation about a random body axis, rotation
///   vector sigma_att n_att [rad]: per-axis attitude error with standard deviation sigma_att),
///   all n ~ N(0, I3), independent between components and steps (white). Draws per call:
///   position xyz, velocity xyz, attitude xyz, rates xyz.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "awquad/math/params.hpp"
#include "awquad/math/rotation.hpp"
#include "awquad/model/rigid_body.hpp"

namespace awquad::world {

struct RangeNoiseConfig {
  double range_sigma_m = 0.0;        ///< sigma_r, range noise standard deviation [m], in [0, 100]
  double dropout_probability = 0.0;  ///< p, probability a hit is lost [-], in [0, 1]
  std::uint64_t seed = 11;           ///< seed of the std::mt19937_64

  /// The [noise.range] keys (math/params.hpp).
  static constexpr auto fields() {
    using N = RangeNoiseConfig;
    return std::tuple{
        field("sigma", &N::range_sigma_m, "m", Range::closed(0.0, 100.0),
              "range noise standard deviation"),
        field("dropout", &N::dropout_probability, "1", Range::closed(0.0, 1.0),
              "probability a hit is lost"),
        field("seed", &N::seed, "seed of the generator"),
    };
  }

  bool enabled() const { return range_sigma_m > 0.0 || dropout_probability > 0.0; }
  /// Throws InputError "<prefix>.<field> = <value>: expected ..." for a value out of range.
  void validate(const std::string& prefix = "noise.range") const;
};

class RangeNoise {
 public:
  /// Validates the config (throws InputError).
  explicit RangeNoise(const RangeNoiseConfig& config);
  /// Applies dropout and range noise to the hits_B [m] of scan number scan_index (0, 1, ...) in
  /// place, keeping the order of the surviving hits; a no-op when disabled. Never allocates (it
  /// only shrinks the vector).
  void apply(std::vector<Vec3>& hits_B, std::uint64_t scan_index);
  const RangeNoiseConfig& config() const { return config_; }

 private:
  RangeNoiseConfig config_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

struct StateNoiseConfig {
  double position_sigma_m = 0.0;    ///< sigma_p per axis of p_W [m], in [0, 100]
  double velocity_sigma_m_s = 0.0;  ///< sigma_v per axis of v_W [m/s], in [0, 100]
  double attitude_sigma_rad = 0.0;  ///< sigma_att per body axis [rad], in [0, 1]
  double rate_sigma_rad_s = 0.0;    ///< sigma_omega per axis of omega_B [rad/s], in [0, 100]
  std::uint64_t seed = 13;          ///< seed of the std::mt19937_64

  /// The [noise.state] keys (math/params.hpp).
  static constexpr auto fields() {
    using N = StateNoiseConfig;
    return std::tuple{
        field("position_sigma", &N::position_sigma_m, "m", Range::closed(0.0, 100.0),
              "standard deviation per axis of p_W"),
        field("velocity_sigma", &N::velocity_sigma_m_s, "m/s", Range::closed(0.0, 100.0),
              "standard deviation per axis of v_W"),
        field("attitude_sigma", &N::attitude_sigma_rad, "rad", Range::closed(0.0, 1.0),
              "standard deviation per body axis of the attitude"),
        field("rate_sigma", &N::rate_sigma_rad_s, "rad/s", Range::closed(0.0, 100.0),
              "standard deviation per axis of omega_B"),
        field("seed", &N::seed, "seed of the generator"),
    };
  }

  bool enabled() const {
    return position_sigma_m > 0.0 || velocity_sigma_m_s > 0.0 || attitude_sigma_rad > 0.0 ||
           rate_sigma_rad_s > 0.0;
  }
  /// Throws InputError "<prefix>.<field> = <value>: expected ..." for a value out of range.
  void validate(const std::string& prefix = "noise.state") const;
};

class StateNoise {
 public:
  /// Validates the config (throws InputError).
  explicit StateNoise(const StateNoiseConfig& config);
  /// The measured state: a noisy copy of `truth` (an exact copy, and no draw, when disabled).
  model::RigidBodyState measure(const model::RigidBodyState& truth);
  const StateNoiseConfig& config() const { return config_; }

 private:
  Vec3 draw3();

  StateNoiseConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace awquad::world
