#include "mader/standoff.hpp"

#include <cmath>

namespace mader {

Vec3 rightOf(const Vec3& p, const Vec3& goal, double side) {
  Vec3 h = goal - p;
  h.z() = 0.0;
  const double n = h.norm();
  const Vec3 dir = n > 1e-6 ? Vec3(h / n) : Vec3(1.0, 0.0, 0.0);
  return p + side * Vec3(dir.y(), -dir.x(), 0.0);
}

void StandoffMonitor::committed(double t, const Vec3& start, const Vec3& end, const Vec3& goal) {
  if (detour_left_ > 0) {
    // A new goal ends the detour; so does the last of its plans.
    if ((goal - detour_goal_).norm() > 1e-9 || --detour_left_ == 0) {
      detour_left_ = 0;
      stalled_ = 0;
    }
    return;
  }
  const double progress = (start - goal).norm() - (end - goal).norm();
  if (progress >= o_.min_progress || (end - goal).norm() < o_.min_progress) {
    stalled_ = 0;
    return;
  }
  if (stalled_ == 0) stalled_since_ = t;
  ++stalled_;
  if (stalled_ >= o_.stalled_plans && t - stalled_since_ >= o_.stalled_s) {
    detour_left_ = o_.detour_plans;
    detour_point_ = rightOf(end, goal, o_.side);
    detour_goal_ = goal;
    ++detours_;
  }
}

Vec3 StandoffMonitor::planningGoal(const Vec3& goal) const {
  if (detour_left_ > 0 && (goal - detour_goal_).norm() <= 1e-9) return detour_point_;
  return goal;
}

}  // namespace mader
