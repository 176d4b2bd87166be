#pragma once
/// @file A sensor-based planner as a guidance law (`[guidance] kind = "grid_astar"`,
/// docs/guidance.md): a horizontal occupancy grid built only from the sensed points the loop
/// passes (GuidanceInput), inflated by the vehicle's radius and a margin, searched with A*
/// (Hart, Nilsson & Raphael 1968) and followed with a carrot point whose velocity command is
/// limited in speed, acceleration and tilt. Unknown cells are free (optimistic), so the
/// vehicle explores; near the goal a terminal law settles it inside the arrival radius.
#include <cstdint>
#include <string>
#include <vector>

#include "awquad/guidance/guidance.hpp"
#include "awquad/math/params.hpp"
#include "awquad/math/rotation.hpp"

namespace awquad::guidance {

/// The planner's parameters ([guidance.params] of kind "grid_astar"), SI units.
struct GridPlannerParams {
  double resolution_m = 0.1;  ///< cell side [m]
  double extent_m = 24.0;     ///< side of the square grid, centred between start and goal [m]
  double inflation_m = 0.35;  ///< hard clearance from a sensed point: vehicle radius + margin [m]
  double clearance_m = 0.9;   ///< soft band: cells closer than this to a point cost more [m]
  double clearance_weight =
      1.0;  ///< extra cost per metre inside the soft band, at the hard edge [1]
  double replan_period_s = 0.2;    ///< least time between two plans of a changed map [s]
  double lookahead_m = 0.8;        ///< carrot distance along the path [m]
  double max_speed_m_s = 1.5;      ///< largest commanded speed [m/s]
  double max_accel_m_s2 = 2.0;     ///< largest change of the command per second [m/s^2]
  double tilt_max_deg = 20.0;      ///< the acceleration limit is also g tan(tilt_max) [deg]
  double altitude_gain_1_s = 1.0;  ///< vertical command per altitude error to the goal [1/s]
  double band_margin_m =
      0.6;  ///< points beyond the vehicle-goal altitude band by more are ignored [m]
  double velocity_gain = 2.0;          ///< extra command per velocity tracking error (gusts) [1]
  double velocity_integral_1_s = 4.0;  ///< integral gain on the velocity tracking error [1/s]
  double correction_max_m_s = 4.0;     ///< largest such correction [m/s]
  double capture_radius_m = 0.8;       ///< terminal mode within this distance of the goal [m]
  double terminal_gain_1_s = 1.2;      ///< terminal command per distance to the goal [1/s]

  /// The keys of [guidance.params] (math/params.hpp): grid_planner_schema() and validate().
  static constexpr auto fields() {
    using P = GridPlannerParams;
    return std::tuple{
        field("resolution_m", &P::resolution_m, "m", Range::closed(0.02, 2.0),
              "cell side of the occupancy grid"),
        field("extent_m", &P::extent_m, "m", Range::closed(1.0, 1000.0),
              "side of the square grid, centred between start and goal"),
        field("inflation_m", &P::inflation_m, "m", Range::closed(0.0, 10.0),
              "hard clearance from a sensed point (vehicle radius + margin)"),
        field("clearance_m", &P::clearance_m, "m", Range::closed(0.0, 20.0),
              "soft band: cells closer to a sensed point cost more"),
        field("clearance_weight", &P::clearance_weight, "1", Range::closed(0.0, 100.0),
              "extra cost in the soft band, at its inner edge"),
        field("replan_period_s", &P::replan_period_s, "s", Range::closed(0.0, 60.0),
              "least time between plans of a changed map"),
        field("lookahead_m", &P::lookahead_m, "m", Range::closed(0.05, 20.0),
              "carrot distance along the path"),
        field("max_speed_m_s", &P::max_speed_m_s, "m/s", Range::closed(0.05, 50.0),
              "largest commanded speed"),
        field("max_accel_m_s2", &P::max_accel_m_s2, "m/s^2", Range::closed(0.05, 100.0),
              "largest rate of change of the command"),
        field("tilt_max_deg", &P::tilt_max_deg, "deg", Range::closed(1.0, 80.0),
              "acceleration limit also g tan(tilt_max)"),
        field("altitude_gain_1_s", &P::altitude_gain_1_s, "1/s", Range::closed(0.0, 100.0),
              "vertical command per altitude error"),
        field("band_margin_m", &P::band_margin_m, "m", Range::closed(0.0, 100.0),
              "points this far beyond the vehicle-goal altitude band are ignored"),
        field("velocity_gain", &P::velocity_gain, "1", Range::closed(0.0, 20.0),
              "extra command per velocity tracking error"),
        field("velocity_integral_1_s", &P::velocity_integral_1_s, "1/s", Range::closed(0.0, 100.0),
              "integral gain on the velocity tracking error"),
        field("correction_max_m_s", &P::correction_max_m_s, "m/s", Range::closed(0.0, 50.0),
              "largest velocity-error correction"),
        field("capture_radius_m", &P::capture_radius_m, "m", Range::closed(0.0, 100.0),
              "terminal mode within this distance of the goal"),
        field("terminal_gain_1_s", &P::terminal_gain_1_s, "1/s", Range::closed(0.01, 100.0),
              "terminal command per distance to the goal"),
    };
  }

  /// Throws InputError "<prefix>.<key> = <value>: expected ..." naming the field, its value and
  /// the allowed range; also for an inflation smaller than the vehicle's radius.
  void validate(double vehicle_radius_m, const std::string& prefix = "guidance.params") const;
  /// From resolved [guidance.params] (the schema below).
  static GridPlannerParams from(const PartParams& p);
};

/// The schema of [guidance.params] for kind "grid_astar": GridPlannerParams::fields().
PartSchema grid_planner_schema();

/// Bytes the planner's grid and search need for `cells` cells.
double grid_planner_bytes(long cells);
/// The largest grid memory the planner accepts [bytes] (checked before the run).
inline constexpr double kGridPlannerMaxBytes = 256.0 * 1024.0 * 1024.0;

/// The largest soft band, in cells (clearance_m / resolution_m): a new occupied cell updates
/// the distance of about pi kMaxClearanceCells^2 cells.
inline constexpr double kMaxClearanceCells = 100.0;

/// The scenario name of the planner.
inline constexpr const char* kGridPlannerKind = "grid_astar";

class GridPlannerGuidance final : public Guidance {
 public:
  /// Validates p (InputError) and the grid's size against kGridPlannerMaxBytes, before
  /// allocating; the grid is centred on the midpoint of start_W and goal_W and must hold both.
  GridPlannerGuidance(const GridPlannerParams& p, const GuidanceSettings& s);
  void reset() override;
  void command(const GuidanceInput& in, GuidanceCommand& out) override;

  // Introspection (tests, docs).
  int cells_per_side() const { return n_; }
  long plans() const { return plans_; }    ///< A* searches since reset()
  bool blocked_at(const Vec3& p_W) const;  ///< is the cell of p_W inside the hard inflation?
  /// The current path, cell centres in W at the plan's altitude [m] (empty before a plan).
  std::vector<Vec3> path_W() const;

 private:
  int cell_of(double x, double y) const;  // -1 outside
  void mark(int cell);
  bool integrate(const GuidanceInput& in);
  bool path_blocked() const;
  void plan(const Vec3& p_W);
  Vec3 carrot(const Vec3& p_W);
  double step_cost(int cell) const;
  bool line_free(const Vec3& a_W, const Vec3& b_W) const;
  /// Free distance from p_W along the unit horizontal dir_W to the hard inflation, up to max_m [m].
  double free_ahead(const Vec3& p_W, const Vec3& dir_W, double max_m) const;

  GridPlannerParams p_;
  double dt_s_;
  double accel_max_;  // min(max_accel, g tan(tilt_max)) [m/s^2]
  double goal_z_;     // goal altitude of the vertical command [m]
  Vec3 goal_W_;
  double x0_, y0_;  // W position of the grid's corner (cell (0,0)'s lower corner) [m]
  int n_;           // cells per side
  int stamp_r_;     // soft band radius in cells
  std::vector<std::int32_t> stamp_offsets_;  // (dx, dy) pairs within the soft band
  std::vector<float> stamp_dist_;            // their distance [m]

  // The map: occupied cells and distance to the nearest occupied cell centre [m].
  std::vector<std::uint8_t> occ_;
  std::vector<float> dist_;
  // A*: scores, parents, visit stamps, the open heap (f, cell).
  std::vector<float> g_;
  std::vector<std::int32_t> parent_;
  std::vector<std::uint32_t> seen_, closed_;
  std::vector<std::pair<float, std::int32_t>> heap_;
  std::uint32_t search_id_ = 0;
  std::vector<std::int32_t> path_;  // cells from start to goal
  std::size_t path_i_ = 0;          // nearest path index reached so far

  bool map_changed_ = false;
  bool have_plan_ = false;
  double last_plan_t_ = -1e300;
  long plans_ = 0;
  Vec3 vel_cmd_W_ = Vec3::Zero();
  Vec3 last_p_W_ = Vec3::Zero();  // for a velocity estimate when the loop gives none
  bool have_last_p_ = false;
  Vec3 integral_W_ = Vec3::Zero();  // integral correction [m/s]
};

}  // namespace awquad::guidance
