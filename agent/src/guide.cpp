#include "mader/guide.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <queue>
#include <sstream>
#include <utility>

namespace mader {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A grid of points lo + i * s per axis (i = 0..n-1, both ends included), with a blocked flag.
struct Grid {
  Vec3 lo = Vec3::Zero();
  Vec3 s = Vec3::Zero();
  std::array<long, 3> n{1, 1, 1};
  std::vector<uint8_t> blocked;

  long size() const { return n[0] * n[1] * n[2]; }
  long index(long i, long j, long k) const { return (k * n[1] + j) * n[0] + i; }
  void coords(long idx, long* i, long* j, long* k) const {
    *i = idx % n[0];
    *j = (idx / n[0]) % n[1];
    *k = idx / (n[0] * n[1]);
  }
  Vec3 point(long idx) const {
    long i, j, k;
    coords(idx, &i, &j, &k);
    return lo + Vec3(i * s[0], j * s[1], k * s[2]);
  }
  long nearest(const Vec3& p) const {
    std::array<long, 3> c{};
    for (int a = 0; a < 3; ++a) {
      const double x = s[a] > 0.0 ? std::round((p[a] - lo[a]) / s[a]) : 0.0;
      c[a] = std::clamp(static_cast<long>(std::isfinite(x) ? x : 0.0), 0L, n[a] - 1);
    }
    return index(c[0], c[1], c[2]);
  }
};

// The moves of the 26-neighbourhood, each with the cells it must find free (the move's target
// and every cell that differs from the start on a non-empty subset of the move's axes), so a
// move never cuts a corner.
struct Move {
  std::array<int, 3> d{};
  double length = 0.0;
  std::vector<std::array<int, 3>> sweep;
};

std::vector<Move> makeMoves(const Vec3& s) {
  std::vector<Move> moves;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        Move m;
        m.d = {dx, dy, dz};
        m.length = Vec3(dx * s[0], dy * s[1], dz * s[2]).norm();
        for (int mask = 1; mask < 8; ++mask) {
          std::array<int, 3> sub{(mask & 1) ? dx : 0, (mask & 2) ? dy : 0, (mask & 4) ? dz : 0};
          if (sub[0] == 0 && sub[1] == 0 && sub[2] == 0) continue;
          bool dup = false;
          for (const auto& q : m.sweep) dup = dup || q == sub;
          if (!dup) m.sweep.push_back(sub);
        }
        moves.push_back(std::move(m));
      }
  return moves;
}

// The nearest free cell to `from` in breadth-first order over the 26-neighbourhood (-1: none).
long nearestFree(const Grid& g, long from) {
  if (!g.blocked[from]) return from;
  std::vector<uint8_t> seen(g.size(), 0);
  std::deque<long> q{from};
  seen[from] = 1;
  while (!q.empty()) {
    const long c = q.front();
    q.pop_front();
    if (!g.blocked[c]) return c;
    long i, j, k;
    g.coords(c, &i, &j, &k);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const long a = i + dx, b = j + dy, e = k + dz;
          if (a < 0 || b < 0 || e < 0 || a >= g.n[0] || b >= g.n[1] || e >= g.n[2]) continue;
          const long m = g.index(a, b, e);
          if (!seen[m]) {
            seen[m] = 1;
            q.push_back(m);
          }
        }
  }
  return -1;
}

}  // namespace

std::string GuideOptions::validate() const {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) return "guide resolution must be > 0";
  if (!(clearance >= 0.0) || !std::isfinite(clearance)) return "guide clearance must be >= 0";
  if (!(margin >= 0.0) || !std::isfinite(margin)) return "guide margin must be >= 0";
  if (max_cells < 8) return "guide max_cells must be >= 8";
  if (max_expansions < 1) return "guide max_expansions must be >= 1";
  if (!(deviation > 0.0) || !std::isfinite(deviation)) return "guide deviation must be > 0";
  if (!(refresh_s > 0.0)) return "guide refresh_s must be > 0";
  return {};
}

const char* toString(GuidePath::Status s) {
  switch (s) {
    case GuidePath::Status::kFound: return "found";
    case GuidePath::Status::kNoPath: return "no_path";
    case GuidePath::Status::kInvalid: return "invalid";
  }
  return "?";
}

bool segmentClearOfBox(const Vec3& a, const Vec3& b, const Box& box, const Vec3& inflate) {
  // Slab test on the closed box [c - e, c + e].
  const Vec3 e = box.half_extent + inflate;
  const Vec3 lo = box.center - e, hi = box.center + e;
  const Vec3 d = b - a;
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (a[k] < lo[k] || a[k] > hi[k]) return true;
      continue;
    }
    double u = (lo[k] - a[k]) / d[k], v = (hi[k] - a[k]) / d[k];
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u);
    t1 = std::min(t1, v);
    if (t0 > t1) return true;
  }
  return false;
}

namespace {

// The first problem of the inputs (options, start, goal, half-extent, boxes, workspace), or "".
std::string invalidInputs(const std::vector<Box>& boxes, const Workspace& workspace,
                          const Vec3& half_extent, const Vec3& start, const Vec3& goal,
                          const GuideOptions& o) {
  if (std::string e = o.validate(); !e.empty()) return e;
  if (!start.allFinite() || !goal.allFinite() || !half_extent.allFinite() ||
      (half_extent.array() < 0.0).any()) {
    return "start, goal and half-extent must be finite (half-extent >= 0)";
  }
  for (size_t b = 0; b < boxes.size(); ++b) {
    if (!boxes[b].center.allFinite() || !boxes[b].half_extent.allFinite() ||
        (boxes[b].half_extent.array() < 0.0).any()) {
      return "boxes[" + std::to_string(b) + "] is not finite or has a negative size";
    }
  }
  if (std::string e = workspace.validate(); !e.empty()) return "workspace: " + e;
  return {};
}

// The grid over the box around start and goal (grown by the margin, cut to the centre's box
// cw), its spacing coarsened until it has at most max_cells points; nothing blocked yet.
Grid sizeGrid(const Vec3& start, const Vec3& goal, const Workspace& cw, const GuideOptions& o) {
  Grid g;
  Vec3 lo = start.cwiseMin(goal).array() - o.margin;
  Vec3 hi = start.cwiseMax(goal).array() + o.margin;
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::clamp(lo[k], cw.min[k], cw.max[k]);
    hi[k] = std::clamp(hi[k], cw.min[k], cw.max[k]);
  }
  g.lo = lo;
  double res = o.resolution;
  for (;;) {
    long total = 1;
    for (int k = 0; k < 3; ++k) {
      const double ext = hi[k] - lo[k];
      const long cells = ext > 0.0 ? static_cast<long>(std::ceil(ext / res - 1e-9)) : 0;
      g.n[k] = cells + 1;
      g.s[k] = cells > 0 ? ext / static_cast<double>(cells) : 0.0;
      total *= g.n[k];
    }
    if (static_cast<size_t>(total) <= o.max_cells) break;
    res *= 1.25;
  }
  return g;
}

// Marks blocked the grid points inside some box grown by `inflate`.
void blockBoxes(const std::vector<Box>& boxes, const Vec3& inflate, Grid* grid) {
  Grid& g = *grid;
  const Vec3& lo = g.lo;
  g.blocked.assign(g.size(), 0);
  for (const Box& b : boxes) {
    std::array<long, 3> from{}, to{};
    bool empty = false;
    for (int k = 0; k < 3; ++k) {
      const double e = b.half_extent[k] + inflate[k];
      if (g.s[k] > 0.0) {
        from[k] = std::max(0L, static_cast<long>(std::ceil((b.center[k] - e - lo[k]) / g.s[k])));
        to[k] = std::min(g.n[k] - 1,
                         static_cast<long>(std::floor((b.center[k] + e - lo[k]) / g.s[k])));
      } else {
        from[k] = 0;
        to[k] = std::abs(lo[k] - b.center[k]) <= e ? 0 : -1;
      }
      empty = empty || from[k] > to[k];
    }
    if (empty) continue;
    for (long k = from[2]; k <= to[2]; ++k)
      for (long j = from[1]; j <= to[1]; ++j)
        for (long i = from[0]; i <= to[0]; ++i) g.blocked[g.index(i, j, k)] = 1;
  }
}

// A* from cell s to cell t with the Euclidean distance (admissible and consistent on this
// grid); true when t was reached, the path then in *parent. Counts expansions into *expansions.
bool aStar(const Grid& g, long s, long t, const GuideOptions& o, std::vector<int32_t>* parent,
           long* expansions) {
  const std::vector<Move> moves = makeMoves(g.s);
  const Vec3 target = g.point(t);
  std::vector<double> cost(g.size(), kInf);
  parent->assign(g.size(), -1);
  std::vector<uint8_t> closed(g.size(), 0);
  using Entry = std::pair<double, long>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  cost[s] = 0.0;
  open.push({(g.point(s) - target).norm(), s});
  while (!open.empty()) {
    const long c = open.top().second;
    open.pop();
    if (closed[c]) continue;
    closed[c] = 1;
    if (c == t) return true;
    if (static_cast<size_t>(++*expansions) >= o.max_expansions) return false;
    long i, j, k;
    g.coords(c, &i, &j, &k);
    for (const Move& m : moves) {
      const long a = i + m.d[0], b = j + m.d[1], e = k + m.d[2];
      if (a < 0 || b < 0 || e < 0 || a >= g.n[0] || b >= g.n[1] || e >= g.n[2]) continue;
      const long nb = g.index(a, b, e);
      if (closed[nb]) continue;
      bool free = true;
      for (const auto& q : m.sweep) {
        if (g.blocked[g.index(i + q[0], j + q[1], k + q[2])]) {
          free = false;
          break;
        }
      }
      if (!free) continue;
      const double nc = cost[c] + m.length;
      if (nc < cost[nb]) {
        cost[nb] = nc;
        (*parent)[nb] = static_cast<int32_t>(c);
        open.push({nc + (g.point(nb) - target).norm(), nb});
      }
    }
  }
  return false;
}

// Shortened by line of sight: from each kept point, the farthest later point the segment to
// which misses every inflated box (a few failures past the last success end the look).
void shortcut(const std::vector<Vec3>& raw, const std::vector<Box>& boxes, const Vec3& inflate,
              std::vector<Vec3>* pts) {
  auto clear = [&](const Vec3& a, const Vec3& b) {
    for (const Box& bx : boxes)
      if (!segmentClearOfBox(a, b, bx, inflate)) return false;
    return true;
  };
  pts->push_back(raw.front());
  size_t i = 0;
  while (i + 1 < raw.size()) {
    size_t best = i + 1;
    int misses = 0;
    for (size_t k = i + 2; k < raw.size() && misses < 16; ++k) {
      if (clear(raw[i], raw[k])) {
        best = k;
        misses = 0;
      } else {
        ++misses;
      }
    }
    pts->push_back(raw[best]);
    i = best;
  }
}

GuidePath planOnGrid(const std::vector<Box>& boxes, const Workspace& workspace,
                     const Vec3& half_extent, const Vec3& start, const Vec3& goal,
                     const GuideOptions& o) {
  GuidePath out;
  out.message = invalidInputs(boxes, workspace, half_extent, start, goal, o);
  if (!out.message.empty()) return out;
  // The box the centre stays in: the workspace shrunk by the half-extent and the clearance
  // (by the half-extent alone when that leaves nothing).
  Workspace cw = workspace.shrunk(half_extent + Vec3::Constant(o.clearance));
  if (!cw.validate().empty()) cw = workspace.shrunk(half_extent);
  if (!cw.validate().empty()) {
    out.message = "the workspace is narrower than the agent's box";
    return out;
  }
  const Vec3 inflate = half_extent + Vec3::Constant(o.clearance);
  Grid g = sizeGrid(start, goal, cw, o);
  out.spacing = g.s.maxCoeff();
  out.cells = g.size();
  blockBoxes(boxes, inflate, &g);

  const long s0 = g.nearest(start), t0 = g.nearest(goal);
  out.start_blocked = g.blocked[s0] != 0;
  out.goal_blocked = g.blocked[t0] != 0;
  const long s = nearestFree(g, s0), t = nearestFree(g, t0);
  if (s < 0 || t < 0) {
    out.status = GuidePath::Status::kNoPath;
    out.message = "no free cell in the grid";
    return out;
  }
  std::vector<int32_t> parent;
  if (!aStar(g, s, t, o, &parent, &out.expansions)) {
    out.status = GuidePath::Status::kNoPath;
    out.message = static_cast<size_t>(out.expansions) >= o.max_expansions
                      ? "the search hit its expansion cap"
                      : "the goal cannot be reached through the static map";
    return out;
  }
  std::vector<Vec3> raw;
  for (long c = t; c >= 0; c = parent[c]) raw.push_back(g.point(c));
  std::reverse(raw.begin(), raw.end());
  if ((raw.front() - start).norm() > 1e-9) raw.insert(raw.begin(), start);
  if ((raw.back() - goal).norm() > 1e-9) raw.push_back(goal);
  shortcut(raw, boxes, inflate, &out.points);
  for (size_t k = 1; k < out.points.size(); ++k) out.length += (out.points[k] - out.points[k - 1]).norm();
  out.status = GuidePath::Status::kFound;
  return out;
}

}  // namespace

GuidePath planGuide(const std::vector<Box>& boxes, const Workspace& workspace,
                    const Vec3& half_extent, const Vec3& start, const Vec3& goal,
                    const GuideOptions& o) {
  // A grid that ends before the way around an obstacle does finds no path: it is tried again
  // over a wider box (3 and 9 times the margin; coarser when that exceeds max_cells).
  GuideOptions wide = o;
  GuidePath p = planOnGrid(boxes, workspace, half_extent, start, goal, wide);
  for (int k = 0; k < 2 && p.status == GuidePath::Status::kNoPath &&
                  static_cast<size_t>(p.expansions) < o.max_expansions;
       ++k) {
    wide.margin = 3.0 * wide.margin + 1.0;
    GuidePath q = planOnGrid(boxes, workspace, half_extent, start, goal, wide);
    q.expansions += p.expansions;
    p = std::move(q);
  }
  return p;
}

PathPoint nearestOnPath(const std::vector<Vec3>& path, const Vec3& p) {
  PathPoint best;
  best.distance = kInf;
  if (path.empty()) return best;
  if (path.size() == 1) {
    best.point = path[0];
    best.distance = (p - path[0]).norm();
    return best;
  }
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    const Vec3 a = path[k], d = path[k + 1] - path[k];
    const double dd = d.squaredNorm();
    const double u = dd > 0.0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
    const Vec3 x = a + u * d;
    const double dist = (p - x).norm();
    if (dist < best.distance) {
      best.segment = k;
      best.u = u;
      best.distance = dist;
      best.point = x;
    }
  }
  return best;
}

namespace {

// Whether the segment from d to x misses every box inflated by `inflate`.
bool seenFrom(const Vec3& d, const Vec3& x, const std::vector<Box>& boxes, const Vec3& inflate) {
  for (const Box& b : boxes)
    if (!segmentClearOfBox(d, x, b, inflate)) return false;
  return true;
}

}  // namespace

PathPoint nearestSeen(const std::vector<Vec3>& path, const Vec3& d, const std::vector<Box>& boxes,
                      const Vec3& inflate, bool* seen) {
  auto visible = [&](const Vec3& x) { return seenFrom(d, x, boxes, inflate); };
  PathPoint n = nearestOnPath(path, d);
  bool ok = path.empty() ? false : visible(n.point);
  if (!ok && path.size() >= 2) {
    PathPoint best;
    best.distance = kInf;
    for (size_t k = 0; k + 1 < path.size(); ++k) {
      const PathPoint q = nearestOnPath({path[k], path[k + 1]}, d);
      if (q.distance < best.distance && visible(q.point)) {
        best = q;
        best.segment = k;
      }
    }
    if (std::isfinite(best.distance)) {
      n = best;
      ok = true;
    }
  }
  if (seen) *seen = ok;
  return n;
}

Vec3 guideExit(const std::vector<Vec3>& path, const Vec3& d, double r,
               const std::vector<Box>& boxes, const Vec3& inflate) {
  auto visible = [&](const Vec3& x) { return seenFrom(d, x, boxes, inflate); };
  // The nearest point of the path that d sees (the plainly nearest one may lie behind a wall
  // the path goes around); the plainly nearest when d sees none.
  const PathPoint n = nearestSeen(path, d, boxes, inflate, nullptr);
  if (path.size() == 1 || n.distance >= r) return n.point;
  Vec3 a = n.point;
  for (size_t k = n.segment; k + 1 < path.size(); ++k) {
    const Vec3 b = path[k + 1];
    const Vec3 ab = b - a;
    // The part of a-b inside the sphere: up to the larger root of |a + u(b - a) - d| = r.
    double u_end = 1.0;
    const bool leaves = (b - d).norm() >= r;
    if (leaves) {
      const Vec3 ad = a - d;
      const double A = ab.squaredNorm(), B = 2.0 * ad.dot(ab), C = ad.squaredNorm() - r * r;
      u_end = std::clamp((-B + std::sqrt(std::max(0.0, B * B - 4.0 * A * C))) / (2.0 * A), 0.0, 1.0);
    }
    if (!boxes.empty()) {
      // The first point of that part that d does not see, sampled every 5 cm, then bisected.
      const double len = u_end * ab.norm();
      const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.05)));
      double u_seen = 0.0;
      for (int i = 1; i <= steps; ++i) {
        const double u = u_end * i / steps;
        if (visible(a + u * ab)) {
          u_seen = u;
          continue;
        }
        double lo = u_seen, hi = u;
        for (int it = 0; it < 20; ++it) {
          const double mid = 0.5 * (lo + hi);
          (visible(a + mid * ab) ? lo : hi) = mid;
        }
        return a + lo * ab;
      }
    }
    if (leaves) return a + u_end * ab;
    a = b;
  }
  return path.back();
}

bool GuideTracker::stale(const Vec3& p, const Vec3& goal, uint64_t map_version, double t,
                         const std::vector<Box>& boxes, const Vec3& inflate) const {
  if (!has_ || map_version != map_version_ || (goal - goal_).norm() > 1e-9) return true;
  if (t - t_ >= o_.refresh_s || t < t_) return true;
  if (path_.points.empty()) return false;
  bool seen = false;
  const PathPoint n = nearestSeen(path_.points, p, boxes, inflate, &seen);
  return !seen || n.distance > o_.deviation;
}

void GuideTracker::update(GuidePath path, const Vec3& goal, uint64_t map_version, double t) {
  path_ = std::move(path);
  if (path_.status != GuidePath::Status::kFound) path_.points.clear();
  has_ = true;
  goal_ = goal;
  map_version_ = map_version;
  t_ = t;
  ++plans_;
}

}  // namespace mader
