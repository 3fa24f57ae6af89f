// Generated agents (formations) and random obstacles: deterministic in their inputs (the
// random ones use std::mt19937_64 with explicit uniform formulas, so they are the same with
// every standard library). See docs/scenarios.md, "Random obstacles".
#include <algorithm>
#include <charconv>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "mader_scenario/scenario.hpp"

namespace mader::scenario {
namespace {

constexpr double kPi = 3.141592653589793238462643383280;

// Random obstacles (addRandomObstacles).
constexpr double kTrefoilHalfExtent = 0.4;  // m: the 0.8 m boxes
constexpr double kTrefoilClearance = 0.3;   // m between the boxes, over the whole orbit
constexpr double kPillarClearance = 0.6;   // m between a pillar and a start or goal box
constexpr double kPillarHalfXY = 0.2;      // m
constexpr double kPillarHalfZ = 2.0;       // m (centred at z = kPillarHalfZ: from the floor)
constexpr double kRandomDiscFactor = 0.8;  // centres in the disc of 0.8 radius
constexpr int kMaxDraws = 1000;            // per obstacle before giving up

std::string fmt(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, r.ptr);
}

// Uniform in [0, 1) from the top 53 bits: the same on every standard library.
double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
double uniform(std::mt19937_64& g, double lo, double hi) { return lo + (hi - lo) * uniform01(g); }

// A point uniform in the disc of radius r around the z-axis.
void uniformDisc(std::mt19937_64& g, double r, double* x, double* y) {
  const double rho = r * std::sqrt(uniform01(g));
  const double theta = 2.0 * kPi * uniform01(g);
  *x = rho * std::cos(theta);
  *y = rho * std::sin(theta);
}

int firstUnusedId(const std::set<int>& used, int from) {
  int id = from;
  while (used.count(id) != 0) ++id;
  return id;
}

// Boxes that every random obstacle keeps clear of: each agent's start and goal.
std::vector<Box> startAndGoalBoxes(const Scenario& s) {
  std::vector<Box> boxes;
  boxes.reserve(2 * s.agents.size());
  for (const AgentSpec& a : s.agents) {
    boxes.push_back(Box{a.start, a.half_extent});
    boxes.push_back(Box{a.goal, a.half_extent});
  }
  return boxes;
}

// True when the box of obstacle m (a trefoil) stays clear of every box in `boxes` by
// `clearance` (less kOrbitSampleTolerance) for all t. The orbit is 2 pi |slower|-periodic; it is
// sampled so finely that every point of it lies within kOrbitSampleTolerance per axis of a
// sample (|dx/dtau|, |dy/dtau| <= 5 s and |dz/dtau| <= 3 s).
bool trefoilClear(const sim::Model& m, const std::vector<Box>& boxes, double clearance) {
  const auto& tr = std::get<sim::Trefoil>(m.motion);
  const Vec3 reach(3.0 * tr.scale, 3.0 * tr.scale, tr.scale);  // |p - offset| per axis
  const Vec3 margin = Vec3::Constant(clearance);
  std::vector<const Box*> near;
  for (const Box& b : boxes) {
    if (boxesOverlap(tr.offset, reach + m.half_extent, b.center, b.half_extent + margin)) {
      near.push_back(&b);
    }
  }
  if (near.empty()) return true;
  const double dtau_max = 2.0 * kOrbitSampleTolerance / (5.0 * tr.scale);
  const int n = std::max(64, static_cast<int>(std::ceil(2.0 * kPi / dtau_max)));
  const double period = 2.0 * kPi * std::abs(tr.slower);
  for (int k = 0; k < n; ++k) {
    const Vec3 p = m.position(period * static_cast<double>(k) / static_cast<double>(n));
    for (const Box* b : near) {
      if (boxesOverlap(p, m.half_extent, b->center, b->half_extent + margin)) return false;
    }
  }
  return true;
}
// True when the box swept by an up-down obstacle (its box stretched by the amplitude along z,
// exactly the union of its boxes over all t) keeps `clearance` from every box in `boxes`.
bool upDownClear(const sim::Model& m, const std::vector<Box>& boxes, double clearance) {
  const auto& ud = std::get<sim::UpDown>(m.motion);
  const Vec3 swept = m.half_extent + Vec3(0.0, 0.0, ud.amplitude);
  const Vec3 margin = Vec3::Constant(clearance);
  return std::none_of(boxes.begin(), boxes.end(), [&](const Box& b) {
    return boxesOverlap(ud.center, swept, b.center, b.half_extent + margin);
  });
}

bool staticClear(const Vec3& c, const Vec3& half, const std::vector<Box>& boxes,
                 double clearance) {
  const Vec3 margin = Vec3::Constant(clearance);
  return std::none_of(boxes.begin(), boxes.end(), [&](const Box& b) {
    return boxesOverlap(c, half, b.center, b.half_extent + margin);
  });
}

// One candidate of group g: the centre (x, y, z), then the phase of the moving kinds.
sim::Model drawCandidate(const RandomGroup& g, std::mt19937_64& rng) {
  Vec3 c;
  for (int k = 0; k < 3; ++k) c[k] = uniform(rng, g.region_min[k], g.region_max[k]);
  switch (g.kind) {
    case RandomKind::kTrefoil: {
      sim::Trefoil tr;
      tr.scale = g.scale;
      tr.slower = g.slower;
      tr.phi = uniform(rng, -2.0 * kPi, 2.0 * kPi);
      tr.offset = c;
      return sim::Model{tr, g.half_extent};
    }
    case RandomKind::kUpDown: {
      // z = -A sin(t / k + phi) + z0 = z0 + A sin(2 pi t / T + phi + pi) with T = 2 pi k.
      sim::UpDown ud;
      ud.center = c;
      ud.amplitude = g.amplitude;
      ud.period = 2.0 * kPi * g.slower;
      ud.phase = uniform(rng, -2.0 * kPi, 2.0 * kPi) + kPi;
      return sim::Model{ud, g.half_extent};
    }
    case RandomKind::kPillar:
      break;
  }
  return sim::Model{sim::Static{c}, g.half_extent};
}

bool candidateClear(const RandomGroup& g, const sim::Model& m,
                    const std::vector<Box>& boxes) {
  switch (g.kind) {
    case RandomKind::kTrefoil:
      return trefoilClear(m, boxes, g.clearance + kOrbitSampleTolerance);
    case RandomKind::kUpDown:
      return upDownClear(m, boxes, g.clearance);
    case RandomKind::kPillar:
      break;
  }
  return staticClear(std::get<sim::Static>(m.motion).center, m.half_extent, boxes,
                     g.clearance);
}
}  // namespace

std::string validateRandomGroup(const RandomGroup& g) {
  const auto positive = [](const Vec3& v) { return v.allFinite() && (v.array() > 0.0).all(); };
  if (g.kind != RandomKind::kTrefoil && g.kind != RandomKind::kPillar &&
      g.kind != RandomKind::kUpDown) {
    return "kind must be trefoil, pillar or updown";
  }
  if (g.count < 0 || g.count > kMaxObstacles) {
    return "count must be in [0, " + std::to_string(kMaxObstacles) + "] (got " +
           std::to_string(g.count) + ")";
  }
  if (!g.region_min.allFinite() || !g.region_max.allFinite()) {
    return "region: min and max must be finite";
  }
  if (!(g.region_min.array() <= g.region_max.array()).all()) {
    return "region: min [" + fmt(g.region_min.x()) + ", " + fmt(g.region_min.y()) + ", " +
           fmt(g.region_min.z()) + "] must be <= max [" + fmt(g.region_max.x()) + ", " +
           fmt(g.region_max.y()) + ", " + fmt(g.region_max.z()) + "] on every axis";
  }
  if (!positive(g.half_extent)) return "half_extent must be finite and > 0 on every axis";
  if (!std::isfinite(g.scale) || !(g.scale > 0.0)) return "scale must be finite and > 0";
  if (!std::isfinite(g.slower) || !(g.slower > 0.0)) return "slower must be finite and > 0";
  if (!std::isfinite(g.amplitude) || !(g.amplitude >= 0.0)) {
    return "amplitude must be finite and >= 0";
  }
  if (!std::isfinite(g.clearance) || !(g.clearance >= 0.0)) {
    return "clearance must be finite and >= 0";
  }
  return {};
}

std::vector<int> addRandomGroups(const std::vector<RandomGroup>& groups, unsigned seed,
                                 Scenario* s) {
  std::vector<int> placed(groups.size(), 0);
  if (s == nullptr) return placed;
  std::mt19937_64 rng(seed);
  const std::vector<Box> keep_clear = startAndGoalBoxes(*s);
  std::set<int> used;
  for (const auto& o : s->dynamic_obstacles) used.insert(o.id);
  for (const auto& o : s->static_obstacles) used.insert(o.id);
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    const RandomGroup& g = groups[gi];
    if (!validateRandomGroup(g).empty()) return placed;
    const bool is_static = g.kind == RandomKind::kPillar;
    for (int i = 0; i < g.count; ++i) {
      bool ok = false;
      for (int draw = 0; draw < kMaxDraws && !ok; ++draw) {
        const sim::Model m = drawCandidate(g, rng);
        if (!candidateClear(g, m, keep_clear)) continue;
        const int id = firstUnusedId(used, is_static ? kFirstStaticId : 0);
        used.insert(id);
        (is_static ? s->static_obstacles : s->dynamic_obstacles).push_back(ObstacleSpec{id, m});
        ok = true;
      }
      if (!ok) return placed;
      ++placed[gi];
    }
  }
  return placed;
}

std::string makeFormation(const std::string& formation, int n, double radius, double z,
                          const AgentSpec& defaults, std::vector<AgentSpec>* out) {
  if (formation != "circle" && formation != "square" && formation != "sphere") {
    return "formation.type must be circle, square or sphere (got '" + formation + "')";
  }
  if (n < 1 || n > kMaxAgents) {
    return "formation.agents must be between 1 and " + std::to_string(kMaxAgents) + " (got " +
           std::to_string(n) + ")";
  }
  if (!std::isfinite(radius) || !(radius > 0.0)) {
    return "formation.radius must be finite and > 0 (got " + fmt(radius) + ")";
  }
  if (!std::isfinite(z)) return "formation.z must be finite";
  if (formation == "square" && n != 8) {
    return "formation.agents must be 8 for a square formation (got " + std::to_string(n) + ")";
  }
  std::vector<AgentSpec> agents(static_cast<size_t>(n), defaults);
  for (int k = 0; k < n; ++k) {
    AgentSpec& a = agents[static_cast<size_t>(k)];
    a.id = k;
    if (formation == "circle") {
      const double theta = 2.0 * kPi * k / n;
      const Vec3 d(radius * std::cos(theta), radius * std::sin(theta), 0.0);
      a.start = Vec3(0.0, 0.0, z) + d;
      a.goal = Vec3(0.0, 0.0, z) - d;
    } else if (formation == "square") {
      // Counter-clockwise from +x: (4, 0), (4, 4), (0, 4), (-4, 4), (-4, 0), (-4, -4), (0, -4), (4,
      // -4).
      static const double kSquare[8][2] = {{4, 0},  {4, 4},   {0, 4},  {-4, 4},
                                           {-4, 0}, {-4, -4}, {0, -4}, {4, -4}};
      const double f = radius / 4.0;
      a.start = Vec3(f * kSquare[k][0], f * kSquare[k][1], z);
      a.goal = Vec3(-a.start.x(), -a.start.y(), z);
    } else {
      const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
      const double h = 1.0 - (2.0 * k + 1.0) / n;
      const double rho = std::sqrt(std::max(0.0, 1.0 - h * h));
      const double phi = golden_angle * k;
      const Vec3 d = radius * Vec3(rho * std::cos(phi), rho * std::sin(phi), h);
      const Vec3 c(0.0, 0.0, z + radius);
      a.start = c + d;
      a.goal = c - d;
    }
  }
  *out = std::move(agents);
  return {};
}

void addRandomObstacles(int dynamic, int pillars, double radius, unsigned seed, Scenario* s) {
  if (s == nullptr || dynamic < 0 || pillars < 0 || !std::isfinite(radius) || !(radius > 0.0)) {
    return;
  }
  dynamic = std::min(dynamic, kMaxObstacles);
  pillars = std::min(pillars, kMaxObstacles);
  std::mt19937_64 rng(seed);
  const double disc = kRandomDiscFactor * radius;
  const std::vector<Box> keep_clear = startAndGoalBoxes(*s);
  double zm = 1.0;
  if (!keep_clear.empty()) {
    zm = 0.0;
    for (const Box& b : keep_clear) zm += b.center.z();
    zm /= static_cast<double>(keep_clear.size());
  }
  std::set<int> used;
  for (const auto& o : s->dynamic_obstacles) used.insert(o.id);
  for (const auto& o : s->static_obstacles) used.insert(o.id);

  for (int i = 0; i < dynamic; ++i) {
    bool placed = false;
    for (int draw = 0; draw < kMaxDraws && !placed; ++draw) {
      sim::Trefoil tr;
      tr.scale = uniform(rng, 0.5, 1.2);
      const double slower = uniform(rng, 1.5, 3.0);
      tr.slower = uniform01(rng) < 0.5 ? -slower : slower;
      tr.phi = uniform(rng, 0.0, 2.0 * kPi);
      uniformDisc(rng, disc, &tr.offset.x(), &tr.offset.y());
      tr.offset.z() = uniform(rng, zm - 0.5, zm + 0.5);
      const sim::Model m{tr, Vec3::Constant(kTrefoilHalfExtent)};
      if (trefoilClear(m, keep_clear, kTrefoilClearance)) {
        const int id = firstUnusedId(used, 0);
        used.insert(id);
        s->dynamic_obstacles.push_back(ObstacleSpec{id, m});
        placed = true;
      }
    }
    if (!placed) break;
  }

  const Vec3 pillar_half(kPillarHalfXY, kPillarHalfXY, kPillarHalfZ);
  const Vec3 margin = Vec3::Constant(kPillarClearance);
  for (int i = 0; i < pillars; ++i) {
    bool placed = false;
    for (int draw = 0; draw < kMaxDraws && !placed; ++draw) {
      Vec3 c(0.0, 0.0, kPillarHalfZ);
      uniformDisc(rng, disc, &c.x(), &c.y());
      const bool clear = std::none_of(keep_clear.begin(), keep_clear.end(), [&](const Box& b) {
        return boxesOverlap(c, pillar_half, b.center, b.half_extent + margin);
      });
      if (clear) {
        const int id = firstUnusedId(used, kFirstStaticId);
        used.insert(id);
        s->static_obstacles.push_back(
            ObstacleSpec{id, sim::Model{sim::Static{c}, pillar_half}});
        placed = true;
      }
    }
    if (!placed) break;
  }
}

}  // namespace mader::scenario
