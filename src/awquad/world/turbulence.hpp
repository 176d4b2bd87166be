#pragma once
/// @file Dryden continuous turbulence, MIL-F-8785C sec. 3.7.2 / MIL-HDBK-1797 low-altitude
/// forms (docs/models.md, "Dryden turbulence").
///
/// Spectra, in spatial frequency Omega [rad/m], one-sided (integral over [0, inf) = sigma^2):
///   Phi_u(Omega) = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2)
///   Phi_v(Omega) = sigma_v^2 (L_v / pi) (1 + 3 (L_v Omega)^2) / (1 + (L_v Omega)^2)^2
///   Phi_w(Omega) = the same with sigma_w, L_w.
/// MIL-HDBK-1797 writes the lateral and vertical spectra with 2 L_v, 2 L_w (and halves those
/// lengths), which is the same spectrum; L here is always the MIL-F-8785C length.
/// Taylor's frozen field: the turbulence is convected past the vehicle at airspeed V, so
/// temporal frequency omega = V Omega and T = L / V [s]. In time the components are the
/// outputs of the shaping filters (with unit-intensity white noise n)
///   u = sigma_u sqrt(2 T_u) / (1 + T_u s) n,
///   v = sigma_v sqrt(T_v) (1 + sqrt(3) T_v s) / (1 + T_v s)^2 n,   w likewise,
/// whose autocorrelations are the Dryden ones
///   R_u(tau) = sigma_u^2 exp(-tau / T_u),
///   R_v(tau) = sigma_v^2 exp(-tau / T_v) (1 - tau / (2 T_v)).
///
/// Low-altitude parameters (h < 1000 ft), h the height above ground and W20 the mean wind at
/// 20 ft (6.1 m): with h in ft,
///   L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2                                  [ft]
///   sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4
/// (W20 = 15 / 30 / 45 kt for light / moderate / severe). The specifications state this
/// form for 10 ft <= h <= 1000 ft; validate() enforces that range; below it, give the
/// parameters directly.
///
/// Discretisation: exact in distribution at the step dt (no approximation of the filters):
/// each filter state is advanced as x_{k+1} = Phi x_k + G n_k with Phi = exp(A dt) in closed
/// form and G G^T = P - Phi P Phi^T, P the stationary covariance (so the sampled sequence has
/// exactly the Dryden autocorrelation at lags k dt), and the state starts from its stationary
/// distribution. Output axes: u along the mean-wind (longitudinal) direction
/// (cos az, sin az, 0) in W, v lateral, 90 deg to the right of it, (-sin az, cos az, 0), w along
/// W +z (down). Output: the turbulence velocity in W [m/s], to add to the mean wind.
#include <cstdint>
#include <random>
#include <string>

#include "awquad/math/params.hpp"
#include "awquad/math/rotation.hpp"

namespace awquad::world {

struct DrydenConfig {
  enum class Parameters { LowAltitude, Direct };

  bool enabled = false;
  Parameters parameters = Parameters::LowAltitude;
  // LowAltitude:
  double altitude_m = 10.0;  ///< h, height above ground [m], in [3.048, 304.8] (10 .. 1000 ft)
  double w20_m_s = 7.72;     ///< W20, mean wind at 20 ft [m/s], in [0, 100] (15 kt = light)
  // Direct:
  Vec3 sigma_m_s{1.0, 1.0, 1.0};      ///< (sigma_u, sigma_v, sigma_w) [m/s], each in [0, 100]
  Vec3 length_m{200.0, 200.0, 50.0};  ///< (L_u, L_v, L_w), MIL-F-8785C form [m], in (0, 1e5]
  // Both:
  /// V, speed of the frozen field past the vehicle [m/s], in (0, 1000]. For a hovering
  /// multirotor it is the mean wind speed, not the (zero) ground speed.
  double airspeed_m_s = 5.0;
  double azimuth_deg = 0.0;  ///< direction of the mean wind (u axis) in W, 0 = +x, 90 = +y [deg]
  std::uint64_t seed = 7;    ///< seed of the generator's std::mt19937_64

  /// The [turbulence] keys (math/params.hpp).
  static constexpr auto fields() {
    using D = DrydenConfig;
    return std::tuple{
        field("enabled", &D::enabled, "add Dryden turbulence to the wind velocity"),
        choice("parameters", &D::parameters, "intensities and lengths from the altitude, or given",
               {{"low_altitude", Parameters::LowAltitude}, {"direct", Parameters::Direct}}),
        field("altitude", &D::altitude_m, "m", Range::closed(10.0 * 0.3048, 1000.0 * 0.3048),
              "low_altitude: height above ground (10 .. 1000 ft)"),
        field("w20", &D::w20_m_s, "m/s", Range::closed(0.0, 100.0),
              "low_altitude: mean wind at 20 ft"),
        field("sigma", &D::sigma_m_s, "m/s", Range::closed(0.0, 100.0),
              "direct: intensities (sigma_u, sigma_v, sigma_w)"),
        field("length", &D::length_m, "m", Range::half_open(0.0, 1e5),
              "direct: scale lengths (L_u, L_v, L_w)"),
        field("airspeed", &D::airspeed_m_s, "m/s", Range::half_open(0.0, 1000.0),
              "speed of the frozen field past the vehicle"),
        field("azimuth_deg", &D::azimuth_deg, "deg", Range::closed(-720.0, 720.0),
              "direction of the mean wind in W"),
        field("seed", &D::seed, "seed of the generator"),
    };
  }

  /// Throws InputError "<prefix>.<field> = <value>: expected ..." for a value out of range.
  void validate(const std::string& prefix = "turbulence") const;
  /// Intensities (sigma_u, sigma_v, sigma_w) [m/s] for the chosen parameters.
  Vec3 sigma() const;
  /// Scale lengths (L_u, L_v, L_w) [m], MIL-F-8785C form, for the chosen parameters.
  Vec3 length() const;
};

/// Low-altitude MIL-F-8785C intensities (sigma_u, sigma_v, sigma_w) [m/s] at height h [m] for
/// the wind W20 [m/s] at 20 ft.
Vec3 dryden_low_altitude_sigma(double altitude_m, double w20_m_s);
/// Low-altitude MIL-F-8785C scale lengths (L_u, L_v, L_w) [m] at height h [m].
Vec3 dryden_low_altitude_length(double altitude_m);

/// Normalised Dryden autocorrelations R(tau) / sigma^2 at time lag tau [s] for T = L / V [s]:
/// longitudinal exp(-tau/T), lateral/vertical exp(-tau/T) (1 - tau/(2T)).
double dryden_longitudinal_correlation(double tau_s, double T_s);
double dryden_transverse_correlation(double tau_s, double T_s);

/// The three shaping filters, stepped at a fixed dt. Allocates nothing after construction.
class DrydenTurbulence {
 public:
  /// Validates the config (throws InputError) and dt_s in (0, 10] [s]; draws the initial state
  /// from the stationary distribution.
  DrydenTurbulence(const DrydenConfig& config, double dt_s);

  /// Advances one step of dt and returns the new turbulence velocity in W [m/s]
  /// (zero, and no random draw, when disabled).
  const Vec3& step();
  /// Current turbulence velocity in W [m/s].
  const Vec3& velocity_W() const { return velocity_W_; }
  /// Current components (u, v, w) along the mean-wind axes [m/s].
  const Vec3& velocity_uvw() const { return uvw_; }
  /// Changes the convection speed V [m/s] (> 0), recomputing the discretisation, e.g. with the
  /// current airspeed; the states are kept.
  void set_airspeed(double airspeed_m_s);
  double dt_s() const { return dt_s_; }

 private:
  void discretise();
  void update_output();

  DrydenConfig config_;
  double dt_s_;
  Vec3 sigma_, length_;
  double airspeed_m_s_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  // u: one state; v, w: two states each (of (1 + sqrt3 T s) / (1 + T s)^2), all normalised to
  // unit stationary variance.
  double u_state_ = 0.0, u_phi_ = 0.0, u_g_ = 0.0;
  Eigen::Vector2d vw_state_[2];
  Eigen::Matrix2d vw_phi_[2], vw_g_[2];
  Eigen::RowVector2d vw_c_[2];
  Vec3 uvw_ = Vec3::Zero(), velocity_W_ = Vec3::Zero();
  Mat3 R_wind_to_W_ = Mat3::Identity();
};

}  // namespace awquad::world
