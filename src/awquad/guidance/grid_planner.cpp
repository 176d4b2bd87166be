#include "awquad/guidance/grid_planner.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::guidance {

namespace {
constexpr float kFar = std::numeric_limits<float>::max();
constexpr double kBlockedCost = 1000.0;  // a blocked cell is entered only if there is no other way
}  // namespace

PartSchema grid_planner_schema() { return part_schema<GridPlannerParams>(); }

GridPlannerParams GridPlannerParams::from(const PartParams& p) {
  return from_part_params<GridPlannerParams>(p);
}

void GridPlannerParams::validate(double vehicle_radius_m, const std::string& p) const {
  validate_fields(*this, p);
  if (!(inflation_m >= vehicle_radius_m))
    throw InputError(p + ".inflation_m = " + format_value(inflation_m) +
                     ": expected at least the vehicle's radius, simulation.collision_radius = " +
                     format_value(vehicle_radius_m) + " m (the inflation is radius + margin)");
  if (!(clearance_m >= inflation_m))
    throw InputError(p + ".clearance_m = " + format_value(clearance_m) +
                     ": expected at least inflation_m = " + format_value(inflation_m) +
                     " m (the soft band lies outside the hard one)");
  if (!(extent_m >= 4.0 * resolution_m))
    throw InputError(p + ".extent_m = " + format_value(extent_m) +
                     ": expected at least 4 cells of resolution_m = " + format_value(resolution_m) +
                     " m");
  // Each newly occupied cell stamps its distance over a disc of clearance_m: bound its cells.
  if (!(clearance_m <= kMaxClearanceCells * resolution_m))
    throw InputError(p + ".clearance_m = " + format_value(clearance_m) + ": expected at most " +
                     format_value(kMaxClearanceCells) + " cells of resolution_m = " +
                     format_value(resolution_m) + " m, i.e. " +
                     format_value(kMaxClearanceCells * resolution_m) +
                     " m: give a smaller clearance_m or a coarser resolution_m");
}

double grid_planner_bytes(long cells) {
  // occ (1) + dist (4) + g (4) + parent (4) + seen (4) + closed (4) + path (4) + heap (9 x 8)
  return static_cast<double>(cells) * (1 + 4 + 4 + 4 + 4 + 4 + 4 + 9 * 8);
}

namespace {
std::string grid_error(const GridPlannerParams& p, double cells_side, double bytes) {
  return "guidance.params.extent_m = " + format_value(p.extent_m) +
         ": a grid of this extent at "
         "resolution_m = " +
         format_value(p.resolution_m) + " has " + format_value(cells_side) + " x " +
         format_value(cells_side) + " cells and would need " +
         format_value(std::round(bytes / (1024.0 * 1024.0))) + " MiB; expected at most " +
         format_value(kGridPlannerMaxBytes / (1024.0 * 1024.0)) +
         " MiB: give a coarser resolution_m or a smaller extent_m";
}
}  // namespace

GridPlannerGuidance::GridPlannerGuidance(const GridPlannerParams& p, const GuidanceSettings& s)
    : p_(p), dt_s_(s.control_dt_s), goal_W_(s.goal_W) {
  p_.validate(s.vehicle_radius_m);
  const double need = std::hypot(s.goal_W.x() - s.start_W.x(), s.goal_W.y() - s.start_W.y()) + 4.0;
  if (p_.extent_m < need)
    throw InputError("guidance.params.extent_m = " + format_value(p_.extent_m) +
                     ": expected at least " + format_value(need) +
                     " m (the horizontal start-goal distance + 4 m), so that the grid holds the "
                     "start, the goal and a way round");
  const double cells_side = std::ceil(p_.extent_m / p_.resolution_m - 1e-9);
  const double cells = cells_side * cells_side;
  const double bytes = grid_planner_bytes(static_cast<long>(std::min(cells, 1e15)));
  if (!(bytes <= kGridPlannerMaxBytes)) throw InputError(grid_error(p_, cells_side, bytes));
  n_ = static_cast<int>(cells_side);
  accel_max_ =
      std::min(p_.max_accel_m_s2, s.gravity_m_s2 * std::tan(p_.tilt_max_deg * M_PI / 180.0));
  goal_z_ = s.goal_W.z();
  const double cx = 0.5 * (s.start_W.x() + s.goal_W.x());
  const double cy = 0.5 * (s.start_W.y() + s.goal_W.y());
  x0_ = cx - 0.5 * n_ * p_.resolution_m;
  y0_ = cy - 0.5 * n_ * p_.resolution_m;
  stamp_r_ = static_cast<int>(std::ceil(p_.clearance_m / p_.resolution_m));
  for (int dy = -stamp_r_; dy <= stamp_r_; ++dy)
    for (int dx = -stamp_r_; dx <= stamp_r_; ++dx) {
      const double d = std::hypot(dx, dy) * p_.resolution_m;
      if (d > p_.clearance_m + 1e-12) continue;
      stamp_offsets_.push_back(dx);
      stamp_offsets_.push_back(dy);
      stamp_dist_.push_back(static_cast<float>(d));
    }
  const std::size_t nc = static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  occ_.assign(nc, 0);
  dist_.assign(nc, kFar);
  g_.assign(nc, 0.0f);
  parent_.assign(nc, -1);
  seen_.assign(nc, 0);
  closed_.assign(nc, 0);
  heap_.reserve(9 * nc + 1);
  path_.reserve(nc);
  reset();
}

void GridPlannerGuidance::reset() {
  std::fill(occ_.begin(), occ_.end(), std::uint8_t{0});
  std::fill(dist_.begin(), dist_.end(), kFar);
  std::fill(seen_.begin(), seen_.end(), 0u);
  std::fill(closed_.begin(), closed_.end(), 0u);
  search_id_ = 0;
  path_.clear();
  path_i_ = 0;
  map_changed_ = false;
  have_plan_ = false;
  last_plan_t_ = -1e300;
  plans_ = 0;
  vel_cmd_W_.setZero();
  last_p_W_.setZero();
  have_last_p_ = false;
  integral_W_.setZero();
}

int GridPlannerGuidance::cell_of(double x, double y) const {
  const double fx = std::floor((x - x0_) / p_.resolution_m);
  const double fy = std::floor((y - y0_) / p_.resolution_m);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < n_ && fy < n_)) return -1;
  return static_cast<int>(fy) * n_ + static_cast<int>(fx);
}

bool GridPlannerGuidance::blocked_at(const Vec3& p_W) const {
  const int c = cell_of(p_W.x(), p_W.y());
  return c >= 0 && dist_[static_cast<std::size_t>(c)] <= p_.inflation_m;
}

std::vector<Vec3> GridPlannerGuidance::path_W() const {
  std::vector<Vec3> out;
  for (const std::int32_t c : path_)
    out.emplace_back(x0_ + ((c % n_) + 0.5) * p_.resolution_m,
                     y0_ + ((c / n_) + 0.5) * p_.resolution_m, goal_z_);
  return out;
}

void GridPlannerGuidance::mark(int cell) {
  occ_[static_cast<std::size_t>(cell)] = 1;
  const int cx = cell % n_, cy = cell / n_;
  for (std::size_t i = 0; i < stamp_dist_.size(); ++i) {
    const int x = cx + stamp_offsets_[2 * i], y = cy + stamp_offsets_[2 * i + 1];
    if (x < 0 || y < 0 || x >= n_ || y >= n_) continue;
    float& d = dist_[static_cast<std::size_t>(y) * static_cast<std::size_t>(n_) +
                     static_cast<std::size_t>(x)];
    d = std::min(d, stamp_dist_[i]);
  }
}

bool GridPlannerGuidance::integrate(const GuidanceInput& in) {
  const double zlo = std::min(in.p_W.z(), goal_z_) - p_.band_margin_m;
  const double zhi = std::max(in.p_W.z(), goal_z_) + p_.band_margin_m;
  bool changed = false;
  for (const Vec3& b : in.points_B) {
    const Vec3 w = in.p_W + in.R_WB * b;
    if (!(w.z() >= zlo && w.z() <= zhi)) continue;
    const int c = cell_of(w.x(), w.y());
    if (c < 0 || occ_[static_cast<std::size_t>(c)]) continue;
    mark(c);
    changed = true;
  }
  return changed;
}

double GridPlannerGuidance::step_cost(int cell) const {
  const double d = dist_[static_cast<std::size_t>(cell)];
  if (d <= p_.inflation_m) return kBlockedCost;
  if (d >= p_.clearance_m) return 1.0;
  const double band = p_.clearance_m - p_.inflation_m;
  return 1.0 + p_.clearance_weight * (p_.clearance_m - d) / band;
}

bool GridPlannerGuidance::path_blocked() const {
  std::size_t i = path_i_;
  // Cells already blocked where the vehicle is (it may be inside the inflation) are left.
  while (i < path_.size() && dist_[static_cast<std::size_t>(path_[i])] <= p_.inflation_m) ++i;
  for (; i < path_.size(); ++i)
    if (dist_[static_cast<std::size_t>(path_[i])] <= p_.inflation_m) return true;
  return false;
}

void GridPlannerGuidance::plan(const Vec3& p_W) {
  // A* (Hart, Nilsson & Raphael 1968) over the 8-connected grid; the octile distance is an
  // admissible heuristic because every step costs at least its length.
  ++plans_;
  ++search_id_;
  const std::uint32_t id = search_id_;
  const double h = p_.resolution_m;
  const auto clamp_cell = [&](double x, double y) {
    const int ix = std::clamp(static_cast<int>(std::floor((x - x0_) / h)), 0, n_ - 1);
    const int iy = std::clamp(static_cast<int>(std::floor((y - y0_) / h)), 0, n_ - 1);
    return iy * n_ + ix;
  };
  const int start = clamp_cell(p_W.x(), p_W.y());
  const int goal = clamp_cell(goal_W_.x(), goal_W_.y());
  const int gx = goal % n_, gy = goal / n_;
  const auto heuristic = [&](int c) {
    const double dx = std::abs(c % n_ - gx), dy = std::abs(c / n_ - gy);
    return h * (std::max(dx, dy) + (M_SQRT2 - 1.0) * std::min(dx, dy));
  };
  heap_.clear();
  const auto cmp = std::greater<std::pair<float, std::int32_t>>();
  g_[static_cast<std::size_t>(start)] = 0.0f;
  parent_[static_cast<std::size_t>(start)] = -1;
  seen_[static_cast<std::size_t>(start)] = id;
  heap_.emplace_back(static_cast<float>(heuristic(start)), start);
  static constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  bool found = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    const int c = heap_.back().second;
    heap_.pop_back();
    const std::size_t cu = static_cast<std::size_t>(c);
    if (closed_[cu] == id) continue;
    closed_[cu] = id;
    if (c == goal) {
      found = true;
      break;
    }
    const int cx = c % n_, cy = c / n_;
    for (int k = 0; k < 8; ++k) {
      const int x = cx + kDx[k], y = cy + kDy[k];
      if (x < 0 || y < 0 || x >= n_ || y >= n_) continue;
      const int nb = y * n_ + x;
      const std::size_t nu = static_cast<std::size_t>(nb);
      if (closed_[nu] == id) continue;
      const double len = k < 4 ? h : M_SQRT2 * h;
      const float gn = static_cast<float>(g_[cu] + len * step_cost(nb));
      if (seen_[nu] == id && g_[nu] <= gn) continue;
      seen_[nu] = id;
      g_[nu] = gn;
      parent_[nu] = c;
      if (heap_.size() == heap_.capacity()) continue;  // cannot happen: <= 8 pushes per cell
      heap_.emplace_back(static_cast<float>(gn + heuristic(nb)), nb);
      std::push_heap(heap_.begin(), heap_.end(), cmp);
    }
  }
  path_.clear();
  path_i_ = 0;
  if (!found) {
    path_.push_back(goal);
    return;
  }
  for (int c = goal; c >= 0; c = parent_[static_cast<std::size_t>(c)]) path_.push_back(c);
  std::reverse(path_.begin(), path_.end());
}

bool GridPlannerGuidance::line_free(const Vec3& a, const Vec3& b) const {
  const double len = std::hypot(b.x() - a.x(), b.y() - a.y());
  const int n = static_cast<int>(std::ceil(len / (0.5 * p_.resolution_m)));
  bool leaving = true;  // samples still in a blocked region around a are allowed
  for (int i = 1; i <= n; ++i) {
    const double f = static_cast<double>(i) / n;
    const int c = cell_of(a.x() + f * (b.x() - a.x()), a.y() + f * (b.y() - a.y()));
    if (c < 0) continue;
    const bool blocked = dist_[static_cast<std::size_t>(c)] <= p_.inflation_m;
    if (!blocked)
      leaving = false;
    else if (!leaving)
      return false;
  }
  return true;
}

double GridPlannerGuidance::free_ahead(const Vec3& p, const Vec3& dir, double max_m) const {
  const double step = 0.5 * p_.resolution_m;
  bool leaving = true;
  for (double s = step; s <= max_m; s += step) {
    const int c = cell_of(p.x() + s * dir.x(), p.y() + s * dir.y());
    if (c < 0) return max_m;
    const bool blocked = dist_[static_cast<std::size_t>(c)] <= p_.inflation_m;
    if (!blocked)
      leaving = false;
    else if (!leaving)
      return s;
  }
  return max_m;
}

Vec3 GridPlannerGuidance::carrot(const Vec3& p_W) {
  const double h = p_.resolution_m;
  const auto centre = [&](std::int32_t c) {
    return Vec3(x0_ + ((c % n_) + 0.5) * h, y0_ + ((c / n_) + 0.5) * h, 0.0);
  };
  // The nearest path cell ahead (within a window, never backwards).
  const std::size_t window = static_cast<std::size_t>(std::ceil(3.0 * p_.lookahead_m / h)) + 4;
  const std::size_t end = std::min(path_.size(), path_i_ + window);
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_i = path_i_;
  for (std::size_t i = path_i_; i < end; ++i) {
    const Vec3 c = centre(path_[i]);
    const double d = std::hypot(c.x() - p_W.x(), c.y() - p_W.y());
    if (d < best) {
      best = d;
      best_i = i;
    }
  }
  path_i_ = best_i;
  // Walk lookahead_m along the path; the last cell is the goal itself.
  double walked = 0.0;
  std::size_t i = path_i_;
  while (i + 1 < path_.size() && walked < p_.lookahead_m) {
    const Vec3 next = centre(path_[i + 1]);
    if (i > path_i_ && !line_free(p_W, next)) break;  // never cut a corner into the inflation
    walked += (next - centre(path_[i])).norm();
    ++i;
  }
  if (i + 1 >= path_.size()) return Vec3(goal_W_.x(), goal_W_.y(), best);
  const Vec3 c = centre(path_[i]);
  return Vec3(c.x(), c.y(), best);  // z carries the distance to the path [m]
}

void GridPlannerGuidance::command(const GuidanceInput& in, GuidanceCommand& out) {
  if (integrate(in)) map_changed_ = true;
  const Vec3 to_goal = goal_W_ - in.p_W;
  const double goal_dist = to_goal.norm();
  Vec3 v_des = Vec3::Zero();
  if (goal_dist <= p_.capture_radius_m) {
    // Terminal mode: speed proportional to the distance, straight to the goal.
    v_des = p_.terminal_gain_1_s * to_goal;
  } else {
    const bool due = in.t_s - last_plan_t_ >= p_.replan_period_s - 1e-12;
    bool replan = !have_plan_;
    if (!replan && map_changed_ && (due || path_blocked())) replan = true;
    Vec3 aim = carrot(in.p_W);
    if (have_plan_ && !replan && aim.z() > 2.0 * p_.lookahead_m && due)
      replan = true;  // off the path
    if (replan) {
      plan(in.p_W);
      have_plan_ = true;
      map_changed_ = false;
      last_plan_t_ = in.t_s;
      aim = carrot(in.p_W);
    }
    Vec3 dir(aim.x() - in.p_W.x(), aim.y() - in.p_W.y(), 0.0);
    const double dn = dir.norm();
    if (dn > 1e-9) dir /= dn;
    // Slower near sensed obstacles; continuous with the terminal law at the capture radius.
    const double remaining = static_cast<double>(path_.size() - path_i_) * p_.resolution_m;
    double speed =
        std::min(p_.max_speed_m_s, p_.terminal_gain_1_s * std::max(remaining, goal_dist));
    const int here = cell_of(in.p_W.x(), in.p_W.y());
    if (here >= 0 && p_.clearance_m > p_.inflation_m) {
      const double d = dist_[static_cast<std::size_t>(here)];
      const double f =
          std::clamp((d - p_.inflation_m) / (p_.clearance_m - p_.inflation_m), 0.4, 1.0);
      speed *= f;
    }
    // Able to stop before the inflation ahead (braking at half the acceleration limit, and
    // one second of reaction for the inner loops' lag).
    if (dn > 1e-9) {
      const double s = std::max(0.0, free_ahead(in.p_W, dir, 4.0) - 0.5 * p_.resolution_m);
      const double a_b = 0.5 * accel_max_;
      speed = std::min(speed, std::max(0.2, std::min(std::sqrt(2.0 * a_b * s), s / 1.0)));
    }
    v_des = speed * dir;
    v_des.z() = p_.altitude_gain_1_s * (goal_z_ - in.p_W.z());
  }
  const double vn = v_des.norm();
  if (vn > p_.max_speed_m_s) v_des *= p_.max_speed_m_s / vn;
  // Rate limit (acceleration and tilt).
  Vec3 dv = v_des - vel_cmd_W_;
  const double dv_max = accel_max_ * dt_s_;
  const double dvn = dv.norm();
  if (dvn > dv_max) dv *= dv_max / dvn;
  Vec3 limited = vel_cmd_W_ + dv;
  // What the vehicle does: the measured velocity, or the last position step.
  Vec3 v_meas = limited;
  if (in.v_W)
    v_meas = *in.v_W;
  else if (have_last_p_ && dt_s_ > 0.0)
    v_meas = (in.p_W - last_p_W_) / dt_s_;
  last_p_W_ = in.p_W;
  have_last_p_ = true;
  // Braking outranks the rate limit: along the way the vehicle moves and the way it is
  // commanded, no faster than it can stop before the inflation (at half the acceleration
  // limit, with a second of reaction for the inner loops' lag).
  if (goal_dist > p_.capture_radius_m)
    for (const Vec3* w : {&v_meas, &limited}) {
      Vec3 u(w->x(), w->y(), 0.0);
      const double un = u.norm();
      if (un < 1e-6) continue;
      u /= un;
      const double s = std::max(0.0, free_ahead(in.p_W, u, 4.0) - 0.5 * p_.resolution_m);
      const double allowed = std::min(std::sqrt(accel_max_ * s), s / 1.0);
      const double along = limited.dot(u);
      if (along > allowed) limited -= (along - allowed) * u;
    }
  const Vec3 err = limited - v_meas;
  integral_W_ += p_.velocity_integral_1_s * dt_s_ * err;
  const double in_n = integral_W_.norm();
  if (in_n > p_.correction_max_m_s) integral_W_ *= p_.correction_max_m_s / in_n;  // no windup
  Vec3 corr = p_.velocity_gain * err + integral_W_;
  const double cn = corr.norm();
  if (cn > p_.correction_max_m_s) corr *= p_.correction_max_m_s / cn;
  // Never toward a sensed point closer than the inflation: remove that component.
  int close = 0;
  for (const Vec3& b : in.points_B) {
    const double r = b.norm();
    if (r < p_.inflation_m && r > 0.0) ++close;
  }
  const auto away = [&](Vec3 u_W) {
    if (close == 0) return u_W;
    for (int pass = 0; pass < 3; ++pass)
      for (const Vec3& b : in.points_B) {
        const double r = b.norm();
        if (!(r < p_.inflation_m) || r <= 0.0) continue;
        const Vec3 u = in.R_WB * b / r;
        const double along = u_W.dot(u);
        if (along > 0.0) u_W -= along * u;
      }
    for (const Vec3& b : in.points_B) {
      const double r = b.norm();
      if (r < p_.inflation_m && r > 0.0 && u_W.dot(in.R_WB * b) > 0.0) return Vec3(Vec3::Zero());
    }
    return u_W;
  };
  vel_cmd_W_ = away(limited);
  const Vec3 v = away(limited + corr);
  out.vel_c_W = v;
  out.attr_W = v_des;
  out.rep_W = v - limited;
  out.n_e = close;
}

}  // namespace awquad::guidance
