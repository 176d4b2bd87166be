#include "awquad/guidance/guidance.hpp"

#include <cmath>

#include "awquad/guidance/grid_planner.hpp"
#include "awquad/math/error.hpp"

namespace awquad::guidance {

void GuidanceParams::validate(const std::string& p) const {
  validate_fields(*this, p);
  const char* ax = "abc";
  for (int i = 0; i < 3; ++i) {
    if (!(outer_axes_m[i] > inner_axes_m[i]))
      throw InputError(p + ".outer_axes[" + std::to_string(i) + "] = " +
                       format_value(outer_axes_m[i]) + ": expected the outer ellipsoid to contain "
                       "the inner one (" + ax[i] + "_o > " + ax[i] + "_i = " +
                       format_value(inner_axes_m[i]) + ")");
  }
  if (max_jerk_m_s3 && !max_accel_m_s2)
    throw InputError(p + ".max_jerk = " + format_value(*max_jerk_m_s3) +
                     ": a jerk limit needs an acceleration limit; give " + p + ".max_accel too");
}

namespace {
// ellipsoid_radius_along given |p| and |p ./ axes|^2 (the same operations on the same values).
double radius_along_given(double norm_p, double quotient_sq) {
  const double q = std::sqrt(quotient_sq);
  return norm_p / q;
}
}  // namespace

double ellipsoid_radius_along(const Vec3& axes, const Vec3& p) {
  return radius_along_given(p.norm(), p.cwiseQuotient(axes).squaredNorm());
}

namespace {
// (47) given outer = |p_B ./ outer_axes|^2 and r = |p_B| (computed once by the caller; each
// is used again for the radii of the ellipsoids along p_B, so nothing is computed twice).
double potential_given_outer(const GuidanceParams& gp, const Vec3& p_B, double outer, double r) {
  if (outer > 1.0) return 0.0;  // R^3 \ E_o
  const double inner = p_B.cwiseQuotient(gp.inner_axes_m).squaredNorm();
  if (inner <= 1.0) return gp.U_max;  // E_i
  const double r_o = radius_along_given(r, outer);
  const double r_i = radius_along_given(r, inner);
  return gp.U_max * (r_o - r) / (r_o - r_i);
}
}  // namespace

double potential_eq47(const GuidanceParams& gp, const Vec3& p_B) {
  return potential_given_outer(gp, p_B, p_B.cwiseQuotient(gp.outer_axes_m).squaredNorm(),
                               p_B.norm());
}

Repulsion repulsive_eq48(const GuidanceParams& gp, const Mat3& R_WB,
                         const std::vector<Vec3>& points_B) {
  Repulsion out;
  Vec3 sum_B = Vec3::Zero();
  for (const Vec3& p : points_B) {
    const double outer = p.cwiseQuotient(gp.outer_axes_m).squaredNorm();
    if (outer > 1.0) continue;  // not in E_o
    const double n = p.norm();
    if (n <= 0.0) continue;  // a point at the centre of mass has no direction
    ++out.n_e;
    sum_B += potential_given_outer(gp, p, outer, n) * p / n;
  }
  if (out.n_e > 0) out.vel_W = -(R_WB * sum_B) / out.n_e;
  return out;
}

Vec3 attractive_eq50(const GuidanceParams& gp, const Vec3& p_g_W) {
  const double d = p_g_W.norm();
  if (d >= gp.d_s) return gp.s_d * p_g_W / d;
  return gp.s_d * p_g_W / gp.d_s;
}

void velocity_command_eq45(const GuidanceParams& gp, const Vec3& p_W, const Mat3& R_WB,
                           const Vec3& goal_W, const std::vector<Vec3>& points_B,
                           GuidanceCommand& c) {
  const Repulsion rep = repulsive_eq48(gp, R_WB, points_B);
  c.rep_W = rep.vel_W;
  c.n_e = rep.n_e;
  c.attr_W = attractive_eq50(gp, goal_W - p_W);
  c.vel_c_W = c.rep_W + c.attr_W;
}

GuidanceCommand velocity_command_eq45(const GuidanceParams& gp, const Vec3& p_W,
                                      const Mat3& R_WB, const Vec3& goal_W,
                                      const std::vector<Vec3>& points_B) {
  GuidanceCommand c;
  velocity_command_eq45(gp, p_W, R_WB, goal_W, points_B, c);
  return c;
}

void terminal_command(const GuidanceParams& gp, const Vec3& p_W, const Mat3& R_WB,
                      const Vec3& goal_W, const std::vector<Vec3>& points_B, GuidanceCommand& c) {
  const Vec3 p_g = goal_W - p_W;
  const double d = p_g.norm();
  const double k = gp.terminal_gain_1_s ? *gp.terminal_gain_1_s : gp.s_d / gp.d_s;
  c.attr_W = k * p_g;
  const double speed = c.attr_W.norm();
  if (speed > gp.s_d) c.attr_W *= gp.s_d / speed;
  // (48) over the points closer than the goal (no allocation: the sum is formed here).
  Vec3 sum_B = Vec3::Zero();
  int n_e = 0;
  for (const Vec3& q : points_B) {
    const double n = q.norm();
    if (!(n < d) || n <= 0.0) continue;
    const double outer = q.cwiseQuotient(gp.outer_axes_m).squaredNorm();
    if (outer > 1.0) continue;
    ++n_e;
    sum_B += potential_given_outer(gp, q, outer, n) * q / n;
  }
  c.n_e = n_e;
  c.rep_W = n_e > 0 ? Vec3(-(R_WB * sum_B) / n_e) : Vec3(Vec3::Zero());
  c.vel_c_W = c.rep_W + c.attr_W;
}

GuidanceRegistry& guidance_registry() {
  // Built on first use, never destroyed.
  static GuidanceRegistry& reg = *[] {
    auto* r = new GuidanceRegistry("guidance");
    r->add({kPaperGuidanceKind,
            "the paper's potential field, eqs. (45)-(50); settings in [guidance]",
            {},
            [](const GuidanceSettings& s) -> std::unique_ptr<Guidance> {
              return std::make_unique<PotentialFieldGuidance>(s.potential_field, s.control_dt_s);
            }});
    r->add({kGridPlannerKind,
            "a sensor-based planner: occupancy grid of the sensed points, A*, carrot pursuit "
            "(docs/guidance.md); settings in [guidance.params]",
            grid_planner_schema(),
            [](const GuidanceSettings& s) -> std::unique_ptr<Guidance> {
              return std::make_unique<GridPlannerGuidance>(GridPlannerParams::from(s.params), s);
            }});
    return r;
  }();
  return reg;
}

void register_guidance(std::string name, std::string doc, PartSchema params,
                       GuidanceFactory make) {
  guidance_registry().add({std::move(name), std::move(doc), std::move(params), std::move(make)});
}

}  // namespace awquad::guidance
