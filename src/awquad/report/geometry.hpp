#pragma once
/// @file Plot geometry: the view box of a run, obstacle wireframes and triangle meshes, and the
/// decimation of traces for plotting. World frame W, z down; nothing here flips axes.
#include <array>
#include <cstddef>
#include <limits>
#include <vector>

#include "awquad/sim/closed_loop.hpp"

namespace awquad::report {

struct Box3 {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void add(const Vec3& p);
  bool empty() const { return !(lo.x() <= hi.x()); }
};

/// The region the figures show: the trajectories, start and goal, grown by a margin, then
/// grown horizontally to take in the parts of the obstacles that lie near the paths. Its
/// vertical extent is the paths' with a small margin: obstacles are cut at it.
Box3 view_box(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs);

/// The obstacle as polylines in W (each a list of points), clipped to `clip`:
/// box edges; cylinder rims, rings and generators; sphere parallels and meridians.
std::vector<std::vector<Vec3>> wireframe(const world::Obstacle& o, const Box3& clip);
/// The obstacle's footprint seen from above, as a closed polygon in (x, y) (box rectangle,
/// cylinder circle, sphere equator); empty if it lies outside `clip`.
std::vector<std::array<double, 2>> footprint(const world::Obstacle& o, const Box3& clip);

/// A triangle mesh (for plotly mesh3d): vertices and index triples.
struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};
Mesh mesh(const world::Obstacle& o, const Box3& clip);

/// A surface as a grid of points (rows of equal length), for gnuplot pm3d: boxes give 6
/// faces, cylinders a side and two caps, spheres one grid.
std::vector<std::vector<std::vector<Vec3>>> surface_grids(const world::Obstacle& o,
                                                          const Box3& clip);

/// Rows kept for a time-series plot (M4): per bucket of consecutive rows, the first and last
/// row and the rows of the minimum and maximum of each value column; sorted, unique. Values
/// that are not finite are always kept. buckets <= 0 or enough buckets keeps every row.
std::vector<std::size_t> m4_rows(const sim::Trace& t,
                                 const std::vector<double sim::TraceRow::*>& columns,
                                 int buckets);

/// Rows kept for a path plot: the first, the last, and each row at least `tol` [m] from the
/// last kept one (and every row with a non-finite position).
std::vector<std::size_t> path_rows(const sim::Trace& t, double tol);

/// Saturation intervals of one signal: [t_start, t_end) runs where state != 0, with the state.
struct Interval {
  double t0, t1;
  int state;
};
/// From per-row states and the row times; a run at the last row ends at t + dt_last.
std::vector<Interval> intervals(const std::vector<double>& t, const std::vector<int>& state,
                                double dt_last);

}  // namespace awquad::report
