// The global guide (docs/planner.md, "The global guide"): a path through the static map from the
// agent to its terminal goal, so that each iteration's local goal g is where that path leaves
// the sphere S rather than the straight projection of the terminal goal, which leads a local
// planner into the near side of a pillar or a wall and keeps it there.
//
// The path is an A* search on a grid over the box around the start and the goal (clipped to the
// workspace), 26-connected without corner cutting, then shortened by line of sight. Only the
// static boxes count: dynamic obstacles and other agents are the local planner's business. Pure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mader/types.hpp"

namespace mader {

struct GuideOptions {
  double resolution = 0.25;  // m: grid spacing (coarsened when the grid would exceed max_cells)
  double clearance = 0.1;    // m kept between the agent's box and a static box, on top of contact
  double margin = 3.0;       // m: the grid covers the box around start and goal widened by this
  size_t max_cells = size_t{1} << 20;
  size_t max_expansions = size_t{1} << 18;  // A* gives up after this many cells (kNoPath)
  // GuideTracker: the path is planned again when the agent is farther than this from it (m),
  // or when it is older than refresh_s (s of simulation time).
  double deviation = 1.0;
  double refresh_s = 5.0;
  std::string validate() const;  // empty when valid
};

struct GuidePath {
  enum class Status {
    kFound,    // path from start to goal through free cells
    kNoPath,   // the goal's cell cannot be reached (or the expansion cap was hit)
    kInvalid,  // bad input (non-finite, invalid workspace or options); see message
  };
  Status status = Status::kInvalid;
  std::string message;
  std::vector<Vec3> points;  // start, waypoints, goal (kFound only)
  double length = 0.0;       // m, along points
  double spacing = 0.0;      // m: the grid spacing used (largest axis)
  long cells = 0, expansions = 0;
  bool start_blocked = false;  // the start's cell was blocked: the path begins at the nearest free cell
  bool goal_blocked = false;   // likewise for the goal
};
const char* toString(GuidePath::Status s);

// A path for an agent of box half-extent h from start to goal that keeps its centre outside
// every box inflated by h + clearance and inside the workspace shrunk by h. Every segment
// between two free waypoints avoids the inflated boxes when the grid spacing is at most twice
// h + clearance (an inflated box wider than a cell that meets the hull of a cell's corners
// contains one of them); the first and last segment, from a blocked start or to a blocked goal,
// are exempt.
GuidePath planGuide(const std::vector<Box>& boxes, const Workspace& workspace,
                    const Vec3& half_extent, const Vec3& start, const Vec3& goal,
                    const GuideOptions& options = {});

// True when the segment a-b misses the box inflated by `inflate` (closed boxes: touching counts
// as a hit).
bool segmentClearOfBox(const Vec3& a, const Vec3& b, const Box& box, const Vec3& inflate);

// The point of the polyline `path` nearest to p, as (segment index, parameter in [0, 1]).
struct PathPoint {
  size_t segment = 0;
  double u = 0.0;
  double distance = 0.0;
  Vec3 point = Vec3::Zero();
};
PathPoint nearestOnPath(const std::vector<Vec3>& path, const Vec3& p);
// The nearest point of the path that d sees past the boxes inflated by `inflate` (no box: the
// nearest point); the plainly nearest with *seen false when d sees none.
PathPoint nearestSeen(const std::vector<Vec3>& path, const Vec3& d, const std::vector<Box>& boxes,
                      const Vec3& inflate, bool* seen);

// The local goal along the path: followed from its point nearest to d, the first point where it
// leaves the sphere of radius r around d, or where d stops seeing it past the boxes inflated by
// `inflate` (a path that goes around a wall must not pull the plan into the wall); its last point
// when it ends inside and in sight; the nearest point itself when that already lies on or
// outside the sphere. "Nearest" is the nearest point d sees when there is one. path needs at
// least one point.
Vec3 guideExit(const std::vector<Vec3>& path, const Vec3& d, double r,
               const std::vector<Box>& boxes = {}, const Vec3& inflate = Vec3::Zero());

// When to plan the guide again: no path yet, a different goal or map, the agent too far from
// the path or seeing none of it past the boxes (inflated by `inflate`), or the path too old.
// Pure: the caller passes the time, the map's version and the boxes near the agent.
class GuideTracker {
 public:
  explicit GuideTracker(GuideOptions o = {}) : o_(o) {}
  const GuideOptions& options() const { return o_; }
  bool stale(const Vec3& p, const Vec3& goal, uint64_t map_version, double t,
             const std::vector<Box>& boxes = {}, const Vec3& inflate = Vec3::Zero()) const;
  void update(GuidePath path, const Vec3& goal, uint64_t map_version, double t);
  // The path to follow: empty when there is none (no map, or no path found).
  const std::vector<Vec3>& path() const { return path_.points; }
  const GuidePath& last() const { return path_; }
  long plans() const { return plans_; }

 private:
  GuideOptions o_;
  GuidePath path_;
  bool has_ = false;
  Vec3 goal_ = Vec3::Zero();
  uint64_t map_version_ = 0;
  double t_ = 0.0;
  long plans_ = 0;
};

}  // namespace mader
