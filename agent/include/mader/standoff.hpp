// Standoffs: two agents at rest face to face, each between the other and its goal. Each plan
// must keep the first intervals on its own side of the plane between them (the hull of an
// interval contains the start point, which touches the other's box), so no plan of one
// replanning step can go around; and the plan that ends closest to the goal is the one that
// stays put. Both then commit plans that do not move, forever (docs/faults-design.md,
// "Standoffs").
//
// The way out is the right-hand rule: an agent whose committed plans have made no progress for
// a while plans towards a point to its right for a few plans, then towards its goal again. Two
// agents face to face turn to opposite sides. Planning towards any point is as safe as
// planning towards the goal: only the objective changes, not the constraints. Pure.
#pragma once

#include "mader/types.hpp"

namespace mader {

struct StandoffOptions {
  double min_progress = 0.05;  // m: a committed plan that gets less closer to the goal stalls
  int stalled_plans = 3;       // a detour starts after this many stalled plans in a row ...
  double stalled_s = 1.0;      // ... spanning at least this long (s, simulation time)
  double side = 1.0;           // m: how far to the right the detour point lies
  int detour_plans = 2;        // committed plans towards the detour point
};

class StandoffMonitor {
 public:
  explicit StandoffMonitor(StandoffOptions o = {}) : o_(o) {}
  // A plan from `start` to `end` was committed at time t while heading for `goal`.
  void committed(double t, const Vec3& start, const Vec3& end, const Vec3& goal);
  // Where the next plan should head for: the goal, or during a detour the detour point.
  Vec3 planningGoal(const Vec3& goal) const;
  bool detouring() const { return detour_left_ > 0; }
  long detours() const { return detours_; }

 private:
  StandoffOptions o_;
  int stalled_ = 0;
  double stalled_since_ = 0.0;
  int detour_left_ = 0;
  Vec3 detour_point_ = Vec3::Zero();
  Vec3 detour_goal_ = Vec3::Zero();  // the goal the detour was made for
  long detours_ = 0;
};

// The point `side` m to the right of the horizontal direction from p to goal (the x axis when
// the goal lies straight above or below p), at p's height.
Vec3 rightOf(const Vec3& p, const Vec3& goal, double side);

}  // namespace mader
