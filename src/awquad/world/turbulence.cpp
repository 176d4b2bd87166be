#include "awquad/world/turbulence.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::world {
namespace {

constexpr double kFtToM = 0.3048;
const double kSqrt3 = std::sqrt(3.0);

/// (0.177 + 0.000823 h) with h in ft, the low-altitude denominator of MIL-F-8785C.
double low_altitude_base(double altitude_m) { return 0.177 + 0.000823 * (altitude_m / kFtToM); }

/// J_n(b) = sum_k (-2 b)^k / (k! (n + k + 1)), so that int_0^dt t^n exp(-2 a t) dt =
/// dt^(n+1) J_n(a dt). Used for b < 0.5, where 40 terms leave a remainder below 1e-40.
double series_J(int n, double b) {
  double term = 1.0, sum = 0.0;  // term = (-2b)^k / k!
  for (int k = 0; k < 40; ++k) {
    sum += term / static_cast<double>(n + k + 1);
    term *= -2.0 * b / static_cast<double>(k + 1);
  }
  return sum;
}

}  // namespace

Vec3 dryden_low_altitude_sigma(double altitude_m, double w20_m_s) {
  const double sigma_w = 0.1 * w20_m_s;
  const double sigma_uv = sigma_w / std::pow(low_altitude_base(altitude_m), 0.4);
  return {sigma_uv, sigma_uv, sigma_w};
}

Vec3 dryden_low_altitude_length(double altitude_m) {
  const double L_uv = altitude_m / std::pow(low_altitude_base(altitude_m), 1.2);  // ft/ft: m
  return {L_uv, L_uv, altitude_m};
}

double dryden_longitudinal_correlation(double tau_s, double T_s) {
  return std::exp(-std::abs(tau_s) / T_s);
}
double dryden_transverse_correlation(double tau_s, double T_s) {
  const double x = std::abs(tau_s) / T_s;
  return std::exp(-x) * (1.0 - 0.5 * x);
}

void DrydenConfig::validate(const std::string& prefix) const { validate_fields(*this, prefix); }

Vec3 DrydenConfig::sigma() const {
  return parameters == Parameters::LowAltitude ? dryden_low_altitude_sigma(altitude_m, w20_m_s)
                                               : sigma_m_s;
}
Vec3 DrydenConfig::length() const {
  return parameters == Parameters::LowAltitude ? dryden_low_altitude_length(altitude_m) : length_m;
}

DrydenTurbulence::DrydenTurbulence(const DrydenConfig& config, double dt_s)
    : config_(config), dt_s_(dt_s), rng_(config.seed) {
  config_.validate();
  require_greater("turbulence dt", dt_s, 0.0);
  require_in_range("turbulence dt", dt_s, 0.0, 10.0);
  sigma_ = config_.sigma();
  length_ = config_.length();
  airspeed_m_s_ = config_.airspeed_m_s;
  const double az = config_.azimuth_deg * kDegToRad;
  R_wind_to_W_ << std::cos(az), -std::sin(az), 0.0,  //
      std::sin(az), std::cos(az), 0.0,               //
      0.0, 0.0, 1.0;
  // States are normalised to unit stationary variance (see discretise()), so the stationary
  // initial state is a standard normal draw.
  u_state_ = 0.0;
  for (auto& x : vw_state_) x.setZero();
  if (config_.enabled) {
    u_state_ = normal_(rng_);
    for (auto& x : vw_state_) {
      x[0] = normal_(rng_);
      x[1] = normal_(rng_);
    }
  }
  discretise();
  update_output();
}

void DrydenTurbulence::set_airspeed(double airspeed_m_s) {
  require_greater("turbulence airspeed", airspeed_m_s, 0.0);
  airspeed_m_s_ = airspeed_m_s;
  discretise();
}

// Longitudinal: z' = -a z + sqrt(2 a) n (unit stationary variance), u = sigma_u z; exact:
//   z_{k+1} = e^{-b} z_k + sqrt(1 - e^{-2b}) n_k,  b = a dt, a = V / L.
// Lateral/vertical: (1 + sqrt3 T s)/(1 + T s)^2 in controllable form x1' = x2,
// x2' = -a^2 x1 - 2 a x2 + n, y = a^2 x1 + sqrt3 a x2, whose stationary covariance is
// P = diag(1/(4a^3), 1/(4a)). Normalising z = P^(-1/2) x gives
//   Phi_z = e^{-b} [[1 + b, b], [-b, 1 - b]],  y = sigma (z1 + sqrt3 z2) / 2,
// and the step covariance Q_z = int_0^dt e^{A t} B B^T e^{A^T t} dt scaled by P^(-1/2):
//   Q11 = 4 b^3 J2,  Q12 = 4 (b^2 J1 - b^3 J2),  Q22 = 4 (b J0 - 2 b^2 J1 + b^3 J2)
// (series J_n, accurate for small b), or Q = I - Phi Phi^T (accurate for b >= 0.5).
void DrydenTurbulence::discretise() {
  const double V = airspeed_m_s_;
  {
    const double b = V * dt_s_ / length_[0];
    u_phi_ = std::exp(-b);
    u_g_ = std::sqrt(-std::expm1(-2.0 * b));
  }
  for (int j = 0; j < 2; ++j) {
    const double b = V * dt_s_ / length_[j + 1];
    const double e = std::exp(-b);
    Eigen::Matrix2d phi;
    phi << e * (1.0 + b), e * b, -e * b, e * (1.0 - b);
    Eigen::Matrix2d Q;
    if (b < 0.5) {
      const double J0 = series_J(0, b), J1 = series_J(1, b), J2 = series_J(2, b);
      const double b2 = b * b, b3 = b2 * b;
      Q(0, 0) = 4.0 * b3 * J2;
      Q(0, 1) = Q(1, 0) = 4.0 * (b2 * J1 - b3 * J2);
      Q(1, 1) = 4.0 * (b * J0 - 2.0 * b2 * J1 + b3 * J2);
    } else {
      Q = Eigen::Matrix2d::Identity() - phi * phi.transpose();
    }
    // 2x2 Cholesky by hand (Q is positive definite for b > 0).
    const double l11 = std::sqrt(Q(0, 0));
    const double l21 = Q(1, 0) / l11;
    const double l22 = std::sqrt(std::max(Q(1, 1) - l21 * l21, 0.0));
    AWQUAD_ASSERT(std::isfinite(l11) && l11 > 0.0 && std::isfinite(l22),
                  "Dryden step covariance is not positive definite");
    vw_phi_[j] = phi;
    vw_g_[j] << l11, 0.0, l21, l22;
    vw_c_[j] << 0.5 * sigma_[j + 1], 0.5 * kSqrt3 * sigma_[j + 1];
  }
}

void DrydenTurbulence::update_output() {
  uvw_[0] = sigma_[0] * u_state_;
  for (int j = 0; j < 2; ++j) uvw_[j + 1] = vw_c_[j] * vw_state_[j];
  velocity_W_ = R_wind_to_W_ * uvw_;
}

const Vec3& DrydenTurbulence::step() {
  if (!config_.enabled) return velocity_W_;
  u_state_ = u_phi_ * u_state_ + u_g_ * normal_(rng_);
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d n;
    n[0] = normal_(rng_);
    n[1] = normal_(rng_);
    vw_state_[j] = vw_phi_[j] * vw_state_[j] + vw_g_[j] * n;
  }
  update_output();
  return velocity_W_;
}

}  // namespace awquad::world
