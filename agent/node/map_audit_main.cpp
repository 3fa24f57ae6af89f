// mader-map-audit: what the agents of a scenario get of its static map. Builds the map as the
// obstacle process does, reads it as an agent does (boxesNear around points every --step m on
// every agent's straight line from start to goal), and prints how many boxes that gives and how
// far they reach beyond the scenario's own static boxes (voxel rounding, coarser depths), beside
// the narrowest gap between those boxes: the free width the agents keep.
//   mader-map-audit SCENARIO [--reach R] [--max-boxes N] [--step S]
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "mader/statistics.hpp"
#include "mader_agent/map_boxes.hpp"
#include "mader_cli/cli.hpp"
#include "mader_scenario/static_map.hpp"

namespace {

using mader::Box;
using mader::Vec3;

// L-infinity distance from p to the box (0 inside).
double distanceTo(const Vec3& p, const Box& b) {
  return ((p - b.center).cwiseAbs() - b.half_extent).cwiseMax(0.0).maxCoeff();
}

// How far the box reaches beyond the union of the true boxes, horizontally and vertically: per
// corner, the per-axis distance to the true box nearest to it (L-infinity), the largest over the
// corners (the boxes are convex and axis-aligned, so a corner is where a box reaches farthest).
Vec3 overhang(const Box& b, const std::vector<Box>& truth) {
  Vec3 worst = Vec3::Zero();
  for (int c = 0; c < 8; ++c) {
    const Vec3 s((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
    const Vec3 p = b.center + s.cwiseProduct(b.half_extent);
    double best = std::numeric_limits<double>::infinity();
    Vec3 per_axis = Vec3::Zero();
    for (const Box& t : truth) {
      const Vec3 d = ((p - t.center).cwiseAbs() - t.half_extent).cwiseMax(0.0);
      if (d.maxCoeff() < best) {
        best = d.maxCoeff();
        per_axis = d;
      }
    }
    worst = worst.cwiseMax(per_axis);
  }
  return worst;
}

// The horizontal gap between two boxes that overlap in height: the largest separation over x
// and y (<= 0: they touch or overlap; +inf when they do not overlap in height).
double horizontalGap(const Box& a, const Box& b) {
  const Vec3 sep = (a.center - b.center).cwiseAbs() - a.half_extent - b.half_extent;
  if (sep.z() > 0) return std::numeric_limits<double>::infinity();
  return std::max(sep.x(), sep.y());
}

// What the reads along the agents' lines gave.
struct Audit {
  std::vector<double> counts, horizontal, vertical;
  long queries = 0, empty = 0, coarse = 0;
};

// The narrowest positive horizontal gap between two of the boxes (+inf when none).
double narrowestGap(const std::vector<Box>& truth) {
  double narrowest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < truth.size(); ++i)
    for (size_t j = i + 1; j < truth.size(); ++j) {
      const double g = horizontalGap(truth[i], truth[j]);
      if (g > 0) narrowest = std::min(narrowest, g);
    }
  return narrowest;
}

// One read around p, as an agent reads the map, into *audit.
void readAt(const octomap::OcTree& tree, const Vec3& p, double reach, int max_boxes,
            const std::vector<Box>& truth, Audit* audit) {
  unsigned up = 0;
  const std::vector<Box> boxes =
      mader::node::boxesNear(tree, p, reach, static_cast<size_t>(max_boxes), &up);
  ++audit->queries;
  audit->counts.push_back(static_cast<double>(boxes.size()));
  Vec3 worst = Vec3::Zero();
  if (!truth.empty())
    for (const Box& b : boxes) worst = worst.cwiseMax(overhang(b, truth));
  if (boxes.empty() && !truth.empty()) {
    // Empty although a static box is within reach: the read gave up.
    for (const Box& t : truth)
      if (distanceTo(p, t) <= reach) {
        ++audit->empty;
        break;
      }
  }
  audit->coarse += up > 0 ? 1 : 0;
  audit->horizontal.push_back(std::max(worst.x(), worst.y()));
  audit->vertical.push_back(worst.z());
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  double reach = 5.0, step = 0.5;
  int max_boxes = 64;
  CLI::App app{"What the agents of a scenario get of its static map: box counts, how far the boxes\n"
               "reach beyond the scenario's static boxes, and the free width left between them.",
               "mader-map-audit"};
  app.add_option("scenario", path, "scenario file (YAML)")->required();
  mader::cli::addNumber(app, "--reach", &reach, "half-size of the cube read around each point (m; the agent: radius + 1)");
  mader::cli::addInteger(app, "--max-boxes", &max_boxes, "boxes per read (the agent's max_map_boxes)");
  mader::cli::addNumber(app, "--step", &step, "spacing of the points on each agent's line (m)");
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (!(reach > 0) || !std::isfinite(reach)) return mader::cli::usageError(app, "--reach must be > 0");
  if (!(step >= 0.01) || !std::isfinite(step)) return mader::cli::usageError(app, "--step must be >= 0.01");
  if (max_boxes < 1 || max_boxes > 100000) return mader::cli::usageError(app, "--max-boxes must be in [1, 100000]");
  mader::scenario::Scenario sc;
  if (const std::string e = mader::scenario::loadScenario(path, &sc); !e.empty()) {
    std::cerr << "mader-map-audit: " << path << ": " << e << "\n";
    return 2;
  }
  std::string err;
  const auto tree = mader::scenario::buildStaticMap(sc, &err);
  if (!tree) {
    std::cerr << "mader-map-audit: " << err << "\n";
    return 2;
  }
  std::vector<Box> truth;
  for (const auto& o : sc.static_obstacles) truth.push_back(o.model.boxAt(0.0));
  const double narrowest = narrowestGap(truth);
  Audit audit;
  const double res = tree->getResolution();
  for (const auto& a : sc.agents) {
    const Vec3 d = a.goal - a.start;
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
    for (int k = 0; k <= n; ++k) {
      readAt(*tree, a.start + d * (static_cast<double>(k) / n), reach, max_boxes, truth, &audit);
    }
  }
  const std::vector<double>& counts = audit.counts;
  const std::vector<double>& horizontal = audit.horizontal;
  const std::vector<double>& vertical = audit.vertical;
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "scenario " << sc.name << ": " << truth.size() << " static boxes, map resolution " << res
            << " m, " << tree->getNumLeafNodes() << " leaves\n";
  if (audit.queries == 0) return 0;
  std::cout << "reads " << audit.queries << " (reach " << reach << " m, at most " << max_boxes << " boxes)"
            << ": boxes median " << mader::quantile(counts, 0.5) << ", p95 " << mader::quantile(counts, 0.95)
            << ", max " << *std::max_element(counts.begin(), counts.end()) << "; reads that gave up " << audit.empty
            << "; reads with a box from a coarser depth " << audit.coarse << "\n";
  if (truth.empty()) return 0;
  const double oh = *std::max_element(horizontal.begin(), horizontal.end());
  std::cout << "boxes beyond the static boxes: horizontally median " << mader::quantile(horizontal, 0.5)
            << " m, max " << oh << " m; vertically max "
            << *std::max_element(vertical.begin(), vertical.end()) << " m\n";
  if (std::isfinite(narrowest)) {
    std::cout << "narrowest horizontal gap between static boxes " << narrowest
              << " m; free width kept >= " << std::max(0.0, narrowest - 2.0 * oh) << " m\n";
  }
  return 0;
}
