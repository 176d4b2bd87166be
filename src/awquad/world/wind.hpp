#pragma once
/// @file External-force (wind) models. The paper's model is a rectangular gust (Section IV).
#include <cmath>
#include <string>

#include "awquad/math/error.hpp"
#include "awquad/math/params.hpp"
#include "awquad/math/rotation.hpp"

namespace awquad::world {

/// Rectangular gust: a constant force of `magnitude_N` along the horizontal direction
/// `azimuth_deg` (0 = +x, 90 = +y, in the z-down world frame) tilted by `elevation_deg`
/// (positive = up, i.e. towards -z), applied for t_start <= t < t_end.
/// Paper: 0.6762 k w_max^2 = 2.000 N along +y for 1 s <= t < 3 s.
struct RectangularGust {
  bool enabled = true;
  double magnitude_N = 2.000118456;  ///< 0.6762 * 7.5e-6 * 628^2 [N]
  double azimuth_deg = 90.0;      ///< [deg]
  double elevation_deg = 0.0;     ///< [deg]
  double t_start_s = 1.0;         ///< [s]
  double t_end_s = 3.0;           ///< [s]

  /// The [wind] keys (math/params.hpp).
  static constexpr auto fields() {
    using W = RectangularGust;
    return std::tuple{
        field("enabled", &W::enabled, "false sets the force to zero"),
        field("magnitude", &W::magnitude_N, "N", Range::closed(0.0, 1e4), "|F_ext|"),
        field("azimuth_deg", &W::azimuth_deg, "deg", Range::closed(-720.0, 720.0),
              "horizontal direction in W: 0 is +x, 90 is +y"),
        field("elevation_deg", &W::elevation_deg, "deg", Range::closed(-90.0, 90.0),
              "tilt, positive up"),
        field("t_start", &W::t_start_s, "s", Range::at_least(0.0), "the force acts from t_start"),
        field("t_end", &W::t_end_s, "s", Range::finite(), "until t_end (>= t_start)"),
    };
  }

  void validate(const std::string& p = "wind") const {
    validate_fields(*this, p);
    if (t_end_s < t_start_s)
      throw InputError(p + ".t_end = " + format_value(t_end_s) + ": expected t_end >= t_start = " +
                       format_value(t_start_s));
  }

  /// Force direction in W (unit vector).
  Vec3 direction_W() const {
    return direction_from_azimuth_elevation_deg(azimuth_deg, elevation_deg);
  }
  /// f_ext_W(t) [N].
  Vec3 force_W(double t_s) const {
    if (!enabled || t_s < t_start_s || t_s >= t_end_s) return Vec3::Zero();
    return magnitude_N * direction_W();
  }
};

}  // namespace awquad::world
