#include "awquad/report/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace awquad::report {

namespace {

constexpr double kPi = 3.14159265358979323846;

Box3 bounds(const world::Obstacle& o) {
  Box3 b;
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, world::Box>) {
          b.add(s.center_W - s.size_m / 2.0);
          b.add(s.center_W + s.size_m / 2.0);
        } else if constexpr (std::is_same_v<T, world::Cylinder>) {
          const Vec3 h(s.radius_m, s.radius_m, s.height_m / 2.0);
          b.add(s.center_W - h);
          b.add(s.center_W + h);
        } else {
          b.add(s.center_W - Vec3::Constant(s.radius_m));
          b.add(s.center_W + Vec3::Constant(s.radius_m));
        }
      },
      o);
  return b;
}

Box3 intersect(const Box3& a, const Box3& b) {
  Box3 r;
  r.lo = a.lo.cwiseMax(b.lo);
  r.hi = a.hi.cwiseMin(b.hi);
  if ((r.lo.array() > r.hi.array()).any()) return Box3{};
  return r;
}

/// The box corners, index bits (x, y, z).
std::array<Vec3, 8> corners(const Box3& b) {
  std::array<Vec3, 8> c;
  for (int i = 0; i < 8; ++i)
    c[i] = Vec3(i & 1 ? b.hi.x() : b.lo.x(), i & 2 ? b.hi.y() : b.lo.y(),
                i & 4 ? b.hi.z() : b.lo.z());
  return c;
}

int segments_for(double radius) {
  return std::clamp(static_cast<int>(std::ceil(2.0 * kPi * radius / 0.05)), 24, 72);
}

}  // namespace

void Box3::add(const Vec3& p) {
  if (!p.allFinite()) return;
  lo = lo.cwiseMin(p);
  hi = hi.cwiseMax(p);
}

Box3 view_box(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs) {
  Box3 core;
  core.add(sc.start_W);
  core.add(sc.goal_W);
  for (const auto& r : runs)
    for (const auto& row : r.trace) core.add(Vec3(row.x, row.y, row.z));
  const double extent = (core.hi - core.lo).maxCoeff();
  const double margin = std::max(0.5, 0.15 * extent);
  // Vertically the box fits the paths (a tall obstacle is cut at its top and bottom);
  // horizontally it takes in the obstacles near the paths.
  const double margin_z = std::max(0.25, 0.08 * extent);
  Box3 grown = core, near = core;
  grown.lo.head<2>().array() -= margin;
  grown.hi.head<2>().array() += margin;
  grown.lo.z() -= margin_z;
  grown.hi.z() += margin_z;
  near.lo.head<2>().array() -= 3.0 * margin;
  near.hi.head<2>().array() += 3.0 * margin;
  near.lo.z() = grown.lo.z();
  near.hi.z() = grown.hi.z();
  Box3 v = grown;
  for (const auto& o : sc.obstacles) {
    const Box3 c = intersect(bounds(o), near);
    if (c.empty()) continue;
    v.add(c.lo);
    v.add(c.hi);
  }
  return v;
}

std::vector<std::vector<Vec3>> wireframe(const world::Obstacle& o, const Box3& clip) {
  std::vector<std::vector<Vec3>> lines;
  const Box3 bb = intersect(bounds(o), clip);
  if (bb.empty()) return lines;
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, world::Box>) {
          const auto c = corners(bb);
          // Bottom and top rectangles, then the four vertical edges.
          for (int z : {0, 4}) lines.push_back({c[z], c[z + 1], c[z + 3], c[z + 2], c[z]});
          for (int i = 0; i < 4; ++i) lines.push_back({c[i], c[i + 4]});
        } else if constexpr (std::is_same_v<T, world::Cylinder>) {
          const int n = segments_for(s.radius_m);
          const double z0 = bb.lo.z(), z1 = bb.hi.z();
          const int rings = std::max(2, static_cast<int>(std::ceil((z1 - z0) / 0.5)) + 1);
          auto at = [&](double a, double z) {
            return Vec3(s.center_W.x() + s.radius_m * std::cos(a),
                        s.center_W.y() + s.radius_m * std::sin(a), z);
          };
          for (int k = 0; k < rings; ++k) {
            const double z = z0 + (z1 - z0) * k / (rings - 1);
            std::vector<Vec3> ring;
            for (int i = 0; i <= n; ++i) ring.push_back(at(2.0 * kPi * i / n, z));
            lines.push_back(std::move(ring));
          }
          for (int i = 0; i < 12; ++i) {
            const double a = 2.0 * kPi * i / 12;
            lines.push_back({at(a, z0), at(a, z1)});
          }
        } else {
          const int n = segments_for(s.radius_m);
          auto at = [&](double lat, double lon) {
            return Vec3(s.center_W.x() + s.radius_m * std::cos(lat) * std::cos(lon),
                        s.center_W.y() + s.radius_m * std::cos(lat) * std::sin(lon),
                        s.center_W.z() + s.radius_m * std::sin(lat));
          };
          for (int k = 1; k < 8; ++k) {  // parallels
            const double lat = -kPi / 2 + kPi * k / 8;
            std::vector<Vec3> ring;
            for (int i = 0; i <= n; ++i) ring.push_back(at(lat, 2.0 * kPi * i / n));
            lines.push_back(std::move(ring));
          }
          for (int m = 0; m < 12; ++m) {  // meridians
            std::vector<Vec3> mer;
            for (int i = 0; i <= n / 2; ++i) mer.push_back(at(-kPi / 2 + kPi * i / (n / 2), kPi * m / 6));
            lines.push_back(std::move(mer));
          }
        }
      },
      o);
  return lines;
}

std::vector<std::array<double, 2>> footprint(const world::Obstacle& o, const Box3& clip) {
  std::vector<std::array<double, 2>> poly;
  const Box3 bb = intersect(bounds(o), clip);
  if (bb.empty()) return poly;
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, world::Box>) {
          poly = {{bb.lo.x(), bb.lo.y()}, {bb.hi.x(), bb.lo.y()}, {bb.hi.x(), bb.hi.y()},
                  {bb.lo.x(), bb.hi.y()}, {bb.lo.x(), bb.lo.y()}};
        } else {
          const int n = segments_for(s.radius_m);
          for (int i = 0; i <= n; ++i) {
            const double a = 2.0 * kPi * i / n;
            poly.push_back({s.center_W.x() + s.radius_m * std::cos(a),
                            s.center_W.y() + s.radius_m * std::sin(a)});
          }
        }
      },
      o);
  return poly;
}

Mesh mesh(const world::Obstacle& o, const Box3& clip) {
  Mesh m;
  const Box3 bb = intersect(bounds(o), clip);
  if (bb.empty()) return m;
  auto quad = [&](int a, int b, int c, int d) {
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  };
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, world::Box>) {
          for (const Vec3& c : corners(bb)) m.vertices.push_back(c);
          quad(0, 1, 3, 2);  // z lo
          quad(4, 5, 7, 6);  // z hi
          quad(0, 1, 5, 4);  // y lo
          quad(2, 3, 7, 6);  // y hi
          quad(0, 2, 6, 4);  // x lo
          quad(1, 3, 7, 5);  // x hi
        } else if constexpr (std::is_same_v<T, world::Cylinder>) {
          const int n = segments_for(s.radius_m);
          const double z0 = bb.lo.z(), z1 = bb.hi.z();
          for (double z : {z0, z1})
            for (int i = 0; i < n; ++i) {
              const double a = 2.0 * kPi * i / n;
              m.vertices.emplace_back(s.center_W.x() + s.radius_m * std::cos(a),
                                      s.center_W.y() + s.radius_m * std::sin(a), z);
            }
          m.vertices.emplace_back(s.center_W.x(), s.center_W.y(), z0);
          m.vertices.emplace_back(s.center_W.x(), s.center_W.y(), z1);
          const int c0 = 2 * n, c1 = 2 * n + 1;
          for (int i = 0; i < n; ++i) {
            const int j = (i + 1) % n;
            quad(i, j, n + j, n + i);
            m.triangles.push_back({c0, i, j});
            m.triangles.push_back({c1, n + i, n + j});
          }
        } else {
          const int nl = 16, nm = 32;
          for (int k = 0; k <= nl; ++k) {
            const double lat = -kPi / 2 + kPi * k / nl;
            for (int i = 0; i < nm; ++i) {
              const double lon = 2.0 * kPi * i / nm;
              m.vertices.emplace_back(s.center_W.x() + s.radius_m * std::cos(lat) * std::cos(lon),
                                      s.center_W.y() + s.radius_m * std::cos(lat) * std::sin(lon),
                                      s.center_W.z() + s.radius_m * std::sin(lat));
            }
          }
          for (int k = 0; k < nl; ++k)
            for (int i = 0; i < nm; ++i) {
              const int j = (i + 1) % nm;
              quad(k * nm + i, k * nm + j, (k + 1) * nm + j, (k + 1) * nm + i);
            }
        }
      },
      o);
  return m;
}

std::vector<std::vector<std::vector<Vec3>>> surface_grids(const world::Obstacle& o,
                                                          const Box3& clip) {
  std::vector<std::vector<std::vector<Vec3>>> grids;
  const Box3 bb = intersect(bounds(o), clip);
  if (bb.empty()) return grids;
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, world::Box>) {
          const auto c = corners(bb);
          auto face = [&](int a, int b, int cc, int d) {
            grids.push_back({{c[a], c[b]}, {c[d], c[cc]}});
          };
          face(0, 1, 3, 2);
          face(4, 5, 7, 6);
          face(0, 1, 5, 4);
          face(2, 3, 7, 6);
          face(0, 2, 6, 4);
          face(1, 3, 7, 5);
        } else if constexpr (std::is_same_v<T, world::Cylinder>) {
          const int n = segments_for(s.radius_m);
          const double z0 = bb.lo.z(), z1 = bb.hi.z();
          auto at = [&](double r, double a, double z) {
            return Vec3(s.center_W.x() + r * std::cos(a), s.center_W.y() + r * std::sin(a), z);
          };
          std::vector<std::vector<Vec3>> side(2), cap0(2), cap1(2);
          for (int i = 0; i <= n; ++i) {
            const double a = 2.0 * kPi * i / n;
            side[0].push_back(at(s.radius_m, a, z0));
            side[1].push_back(at(s.radius_m, a, z1));
            cap0[0].push_back(at(0.0, a, z0));
            cap0[1].push_back(at(s.radius_m, a, z0));
            cap1[0].push_back(at(0.0, a, z1));
            cap1[1].push_back(at(s.radius_m, a, z1));
          }
          grids.push_back(std::move(side));
          grids.push_back(std::move(cap0));
          grids.push_back(std::move(cap1));
        } else {
          const int nl = 16, nm = 32;
          std::vector<std::vector<Vec3>> g;
          for (int k = 0; k <= nl; ++k) {
            const double lat = -kPi / 2 + kPi * k / nl;
            std::vector<Vec3> row;
            for (int i = 0; i <= nm; ++i) {
              const double lon = 2.0 * kPi * i / nm;
              row.emplace_back(s.center_W.x() + s.radius_m * std::cos(lat) * std::cos(lon),
                               s.center_W.y() + s.radius_m * std::cos(lat) * std::sin(lon),
                               s.center_W.z() + s.radius_m * std::sin(lat));
            }
            g.push_back(std::move(row));
          }
          grids.push_back(std::move(g));
        }
      },
      o);
  return grids;
}

std::vector<std::size_t> m4_rows(const sim::Trace& t,
                                 const std::vector<double sim::TraceRow::*>& columns,
                                 int buckets) {
  const std::size_t n = t.size();
  std::vector<std::size_t> keep;
  if (buckets <= 0 || n <= 4 * static_cast<std::size_t>(buckets) * (1 + columns.size())) {
    keep.resize(n);
    for (std::size_t k = 0; k < n; ++k) keep[k] = k;
    return keep;
  }
  const std::size_t nb = static_cast<std::size_t>(buckets);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t k0 = b * n / nb, k1 = (b + 1) * n / nb;  // [k0, k1)
    if (k0 >= k1) continue;
    keep.push_back(k0);
    keep.push_back(k1 - 1);
    for (auto m : columns) {
      std::size_t imin = k0, imax = k0;
      for (std::size_t k = k0; k < k1; ++k) {
        const double v = t[k].*m;
        if (!std::isfinite(v)) {
          keep.push_back(k);
          continue;
        }
        if (!(v >= t[imin].*m)) imin = k;
        if (!(v <= t[imax].*m)) imax = k;
      }
      keep.push_back(imin);
      keep.push_back(imax);
    }
  }
  std::sort(keep.begin(), keep.end());
  keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  return keep;
}

std::vector<std::size_t> path_rows(const sim::Trace& t, double tol) {
  std::vector<std::size_t> keep;
  if (t.empty()) return keep;
  keep.push_back(0);
  Vec3 last(t[0].x, t[0].y, t[0].z);
  for (std::size_t k = 1; k + 1 < t.size(); ++k) {
    const Vec3 p(t[k].x, t[k].y, t[k].z);
    if (!p.allFinite() || !last.allFinite() || (p - last).norm() >= tol) {
      keep.push_back(k);
      last = p;
    }
  }
  if (t.size() > 1) keep.push_back(t.size() - 1);
  return keep;
}

std::vector<Interval> intervals(const std::vector<double>& t, const std::vector<int>& state,
                                double dt_last) {
  std::vector<Interval> out;
  const std::size_t n = std::min(t.size(), state.size());
  std::size_t k = 0;
  while (k < n) {
    if (state[k] == 0) {
      ++k;
      continue;
    }
    std::size_t j = k;
    while (j + 1 < n && state[j + 1] == state[k]) ++j;
    out.push_back({t[k], j + 1 < n ? t[j + 1] : t[j] + dt_last, state[k]});
    k = j + 1;
  }
  return out;
}

}  // namespace awquad::report
