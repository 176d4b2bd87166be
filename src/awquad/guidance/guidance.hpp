#pragma once
/// @file Guidance: the interface the closed loop asks for a velocity command (Guidance), the
/// registry a scenario names one from (`[guidance] kind`), and the paper's potential-field
/// guidance of Section III-B, eqs. (45)-(50), from [14] (PotentialFieldGuidance, the default).
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "awquad/guidance/command_shaping.hpp"
#include "awquad/math/params.hpp"
#include "awquad/math/registry.hpp"
#include "awquad/math/rotation.hpp"

namespace awquad::guidance {

/// Guidance parameters of Section IV.
struct GuidanceParams {
  Vec3 inner_axes_m{0.84, 0.7, 0.36};  ///< (a_i, b_i, c_i) of E_i, along body x, y, z [m]
  Vec3 outer_axes_m{1.65, 1.12, 0.83}; ///< (a_o, b_o, c_o) of E_o [m]
  double U_max = 5.5;                  ///< maximum potential [m/s]
  double s_d = 2.87;                   ///< desired speed [m/s]
  double d_s = 2.87;                   ///< stopping distance [m]
  /// Terminal mode (not from the paper; docs/guidance.md): within this distance of the goal
  /// [m] the command is terminal_command(). Unset: off, the paper's law everywhere.
  std::optional<double> terminal_radius_m;
  /// Terminal speed per distance to the goal [1/s]; unset: s_d / d_s.
  std::optional<double> terminal_gain_1_s;
  /// Command shaping (not from the paper; docs/guidance.md): the command's acceleration at
  /// most this [m/s^2]. Unset: off, the paper's command (45) as it is.
  std::optional<double> max_accel_m_s2;
  /// The command's jerk at most this [m/s^3] (needs max_accel). Unset: acceleration limit only.
  std::optional<double> max_jerk_m_s3;

  /// The shaping limits of these settings.
  CommandLimits command_limits() const { return {max_accel_m_s2, max_jerk_m_s3}; }

  /// The [guidance] keys of the potential field (math/params.hpp).
  static constexpr auto fields() {
    using G = GuidanceParams;
    return std::tuple{
        field("inner_axes", &G::inner_axes_m, "m", Range::closed(1e-6, 1e3),
              "semi-axes of the inner ellipsoid E_i, eq. (46)"),
        field("outer_axes", &G::outer_axes_m, "m", Range::closed(1e-6, 1e3),
              "semi-axes of the outer ellipsoid E_o, eq. (46)"),
        field("U_max", &G::U_max, "m/s", Range::closed(0.0, 1e3), "maximum potential, eq. (47)"),
        field("s_d", &G::s_d, "m/s", Range::closed(0.0, 1e3), "desired speed, eq. (50)"),
        field("d_s", &G::d_s, "m", Range::closed(1e-6, 1e4), "stopping distance, eq. (50)"),
        field("terminal_radius", &G::terminal_radius_m, "m", Range::closed(0.0, 1e3),
              "terminal mode within this distance of the goal (unset: off)"),
        field("terminal_gain", &G::terminal_gain_1_s, "1/s", Range::closed(1e-3, 1e3),
              "terminal speed per distance to the goal (unset: s_d / d_s)"),
        field("max_accel", &G::max_accel_m_s2, "m/s^2", Range::closed(1e-3, 1e3),
              "command shaping: the command's acceleration limit (unset: off)"),
        field("max_jerk", &G::max_jerk_m_s3, "m/s^3", Range::closed(1e-3, 1e6),
              "command shaping: the command's jerk limit (unset: none; needs max_accel)"),
    };
  }

  void validate(const std::string& prefix = "guidance") const;
};

/// r(p): radius of the ellipsoid with semi-axes `axes` along the direction of p [m]
/// (paper_notes §4): r(p) = |p| / sqrt(px^2/a^2 + py^2/b^2 + pz^2/c^2).
double ellipsoid_radius_along(const Vec3& axes, const Vec3& p);

/// Potential U(p) of eq. (47) [m/s] for an obstacle point p_B relative to the vehicle,
/// resolved in the body frame: 0 outside E_o, U_max inside E_i, linear in |p| between.
double potential_eq47(const GuidanceParams& gp, const Vec3& p_B);

/// Repulsive command of eq. (48) [m/s] in W, with the count n_e of points inside E_o.
struct Repulsion {
  Vec3 vel_W = Vec3::Zero();
  int n_e = 0;
};
/// eq. (48): -(1/n_e) sum_i U(p_i) O^T p_i/|p_i|, with O^T = R_WB (paper_notes §1).
Repulsion repulsive_eq48(const GuidanceParams& gp, const Mat3& R_WB,
                         const std::vector<Vec3>& points_B);

/// Attractive command of eq. (50) [m/s] in W; p_g_W = goal - position.
Vec3 attractive_eq50(const GuidanceParams& gp, const Vec3& p_g_W);

/// Full velocity command (45) [m/s] in W.
struct GuidanceCommand {
  Vec3 vel_c_W = Vec3::Zero();
  Vec3 rep_W = Vec3::Zero();
  Vec3 attr_W = Vec3::Zero();
  int n_e = 0;
};
GuidanceCommand velocity_command_eq45(const GuidanceParams& gp, const Vec3& p_W,
                                      const Mat3& R_WB, const Vec3& goal_W,
                                      const std::vector<Vec3>& points_B);
/// velocity_command_eq45() written into out (the same values, not copied from a temporary).
/// out must not be one of the inputs.
void velocity_command_eq45(const GuidanceParams& gp, const Vec3& p_W, const Mat3& R_WB,
                           const Vec3& goal_W, const std::vector<Vec3>& points_B,
                           GuidanceCommand& out);

/// Terminal mode of the paper's guidance (not from the paper): within gp.terminal_radius_m of
/// the goal, the attraction is terminal_gain (goal - p) (speed proportional to the distance,
/// at most s_d) and only sensed points closer to the vehicle than the goal repel, by (48)
/// over those points; so the vehicle settles at the goal. Written into out.
void terminal_command(const GuidanceParams& gp, const Vec3& p_W, const Mat3& R_WB,
                      const Vec3& goal_W, const std::vector<Vec3>& points_B, GuidanceCommand& out);

/// What a guidance law is given at control step k (valid during the call). SI, W z down.
struct GuidanceInput {
  double t_s;                          ///< t_k [s]
  const Vec3& p_W;                     ///< position the vehicle knows [m]
  const Mat3& R_WB;                    ///< attitude the vehicle knows (body to world)
  const Vec3& goal_W;                  ///< goal [m]
  const std::vector<Vec3>& points_B;   ///< obstacle points in B within sensing_radius_m() [m]
  const Vec3* v_W = nullptr;           ///< velocity the vehicle knows [m/s] (nullptr: not given)
};

/// The guidance interface (abstract): a velocity command for the controller every control
/// step. command() must not allocate.
class Guidance {
 public:
  virtual ~Guidance() = default;
  /// A new run starts.
  virtual void reset() {}
  /// The command for [t_k, t_k+1), written into out (ClosedLoop passes its step record,
  /// filled in place; it holds an older step's command on entry: write every field).
  /// vel_c_W drives the controller, the other fields are for the trace (zero if the law has
  /// no such terms).
  virtual void command(const GuidanceInput& in, GuidanceCommand& out) = 0;
  /// Obstacle points farther than this from the vehicle cannot change the command, so the
  /// loop does not pass them (it keeps a relative margin of 1e-9 on the square for rounding)
  /// [m]. Default: all points are passed.
  virtual double sensing_radius_m() const { return std::numeric_limits<double>::infinity(); }
};

/// g.command(in, out) into a fresh record, returned (a convenience for tests and scripts).
inline GuidanceCommand command(Guidance& g, const GuidanceInput& in) {
  GuidanceCommand out;
  g.command(in, out);
  return out;
}

/// The paper's guidance: eq. (45) with (47)-(50), optionally with the terminal mode and the
/// command shaping (both off by default).
class PotentialFieldGuidance final : public Guidance {
 public:
  /// control_dt_s [s]: the period command() is called at (used by the command shaping).
  PotentialFieldGuidance(const GuidanceParams& gp, double control_dt_s)
      : gp_(gp), shaper_(control_dt_s, gp.command_limits()) {}
  void reset() override { shaper_.reset(); }
  void command(const GuidanceInput& in, GuidanceCommand& out) override {
    if (gp_.terminal_radius_m && (in.goal_W - in.p_W).norm() <= *gp_.terminal_radius_m)
      terminal_command(gp_, in.p_W, in.R_WB, in.goal_W, in.points_B, out);
    else
      velocity_command_eq45(gp_, in.p_W, in.R_WB, in.goal_W, in.points_B, out);
    // rep_W and attr_W stay the law's terms; the controller gets the shaped sum.
    if (shaper_.active()) out.vel_c_W = shaper_.step(out.vel_c_W);
  }
  /// A point farther than the largest semi-axis of the outer ellipsoid E_o is outside it
  /// whatever the attitude, so it has no potential (47).
  double sensing_radius_m() const override { return gp_.outer_axes_m.maxCoeff(); }

 private:
  GuidanceParams gp_;
  CommandShaper shaper_;
};

/// The scenario name of the paper's guidance, the default kind.
inline constexpr const char* kPaperGuidanceKind = "potential_field";

/// What a guidance factory is given.
struct GuidanceSettings {
  const GuidanceParams& potential_field;  ///< the scenario's [guidance] keys (the paper's)
  double control_dt_s;                    ///< control period [s]
  const PartParams& params;                   ///< [guidance.params] resolved against the schema
  Vec3 start_W = Vec3::Zero();                ///< the mission's start [m] (W, z down)
  Vec3 goal_W = Vec3::Zero();                 ///< the mission's goal [m]
  double gravity_m_s2 = 9.81;                 ///< the vehicle's gravity [m/s^2]
  double vehicle_radius_m = 0.15;             ///< simulation.collision_radius [m]
};
using GuidanceFactory = std::function<std::unique_ptr<Guidance>(const GuidanceSettings&)>;
using GuidanceRegistry = Registry<GuidanceFactory>;

/// The process-wide registry of guidance laws ("potential_field" already in it).
GuidanceRegistry& guidance_registry();
/// Registers a guidance law under `name` (a safe name); throws InputError if taken or unsafe.
void register_guidance(std::string name, std::string doc, PartSchema params, GuidanceFactory make);

}  // namespace awquad::guidance
