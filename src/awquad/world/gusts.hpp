#pragma once
/// @file "1-cosine" discrete gust, MIL-F-8785C sec. 3.7.3 (docs/models.md, "Discrete gust").
///
/// With x = V (t - t0) the distance travelled into the gust [m] (frozen field passing the
/// vehicle at speed V), length d_m [m] and amplitude V_m, the profile g in [0, 1] is
///   Ramp      (MIL-F-8785C, the form of the specification: builds up over d_m, then holds)
///               g = 0 for x < 0;  (1 - cos(pi x / d_m)) / 2 for 0 <= x <= d_m;  1 for x > d_m
///   FullCycle (the rise followed by its mirror image, the usual finite "1-cos" gust, e.g. the
///             gust of FAR/CS 25.341 with gradient distance H = d_m)
///               g = (1 - cos(pi x / d_m)) / 2 for 0 <= x <= 2 d_m;  0 otherwise.
/// Both are continuous with a continuous first derivative. The gust acts along a fixed unit
/// direction in W given like the paper's RectangularGust (azimuth from +x towards +y,
/// elevation positive up, i.e. towards -z), either
///   - as a wind velocity V_m g(t) dir_W [m/s], which reaches the vehicle only through the
///     aerodynamic drag (model/aerodynamics.hpp; no drag, no effect), or
///   - as a force F_m g(t) dir_W [N] on the centre of mass, a smooth variant of the paper's
///     rectangular force gust (f_ext_W).
#include <string>

#include "awquad/math/params.hpp"
#include "awquad/math/rotation.hpp"

namespace awquad::world {

struct OneCosineGust {
  enum class Shape { FullCycle, Ramp };
  enum class ActsAs { WindVelocity, Force };

  bool enabled = false;
  Shape shape = Shape::FullCycle;
  ActsAs acts_as = ActsAs::WindVelocity;
  double amplitude_m_s = 5.0;  ///< V_m, used as a wind velocity [m/s], in [0, 100]
  double amplitude_N = 2.0;    ///< F_m, used as a force [N], in [0, 1e4]
  double length_m = 10.0;      ///< d_m, gust length (build-up distance) [m], in (0, 1e5]
  double speed_m_s = 5.0;      ///< V, speed of the gust past the vehicle [m/s], in (0, 1000]
  double t_start_s = 1.0;      ///< t0, gust onset [s], >= 0
  double azimuth_deg = 90.0;   ///< [deg], in [-720, 720]
  double elevation_deg = 0.0;  ///< [deg], in [-90, 90]

  /// The [gust_1cos] keys (math/params.hpp).
  static constexpr auto fields() {
    using G = OneCosineGust;
    return std::tuple{
        field("enabled", &G::enabled, "add the gust"),
        choice("shape", &G::shape, "up and down again, or up and staying",
               {{"full_cycle", Shape::FullCycle}, {"ramp", Shape::Ramp}}),
        choice("acts_as", &G::acts_as, "a wind velocity (needs [drag]) or a force",
               {{"wind_velocity", ActsAs::WindVelocity}, {"force", ActsAs::Force}}),
        field("amplitude_m_s", &G::amplitude_m_s, "m/s", Range::closed(0.0, 100.0),
              "V_m, used as a wind velocity"),
        field("amplitude_N", &G::amplitude_N, "N", Range::closed(0.0, 1e4), "F_m, used as a force"),
        field("length", &G::length_m, "m", Range::half_open(0.0, 1e5),
              "d_m, the build-up distance"),
        field("speed", &G::speed_m_s, "m/s", Range::half_open(0.0, 1000.0),
              "speed of the gust past the vehicle"),
        field("t_start", &G::t_start_s, "s", Range::at_least(0.0), "onset"),
        field("azimuth_deg", &G::azimuth_deg, "deg", Range::closed(-720.0, 720.0),
              "horizontal direction in W"),
        field("elevation_deg", &G::elevation_deg, "deg", Range::closed(-90.0, 90.0),
              "tilt, positive up"),
    };
  }

  /// Throws InputError "<prefix>.<field> = <value>: expected ..." for a value out of range.
  void validate(const std::string& prefix = "gust_1cos") const;

  /// Build-up time d_m / V [s]; the FullCycle gust lasts twice as long.
  double rise_time_s() const { return length_m / speed_m_s; }
  /// Unit direction in W.
  Vec3 direction_W() const;
  /// g(t) in [0, 1] (ignores `enabled`).
  double profile(double t_s) const;
  /// Wind velocity in W [m/s]: V_m g(t) dir_W when enabled and acting as a wind, else 0.
  Vec3 velocity_W(double t_s) const;
  /// Force in W [N]: F_m g(t) dir_W when enabled and acting as a force, else 0.
  Vec3 force_W(double t_s) const;
};

}  // namespace awquad::world
