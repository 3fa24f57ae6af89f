#include "mader/hull.hpp"

#include <cstdio>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace mader {

namespace {

FILE* qhullSink() {
  // Qhull writes diagnostics to a FILE*; the library never prints, so send them nowhere.
  static FILE* sink = std::fopen("/dev/null", "w");
  return sink;
}

}  // namespace

Points3 convexHullVertices(const Points3& points) {
  const int n = static_cast<int>(points.cols());
  if (n < 5) return points;  // a tetrahedron (or less) is its own vertex set
  FILE* sink = qhullSink();
  if (sink == nullptr) return points;
  std::vector<coordT> coords(points.data(), points.data() + 3 * n);
  qhT qh_qh;
  qhT* qh = &qh_qh;
  QHULL_LIB_CHECK
  qh_zero(qh, sink);
  char flags[] = "qhull Qt";
  const int exitcode = qh_new_qhull(qh, 3, n, coords.data(), False, flags, nullptr, sink);
  Points3 out;
  if (exitcode == 0) {
    std::vector<int> ids;
    vertexT* vertex;
    FORALLvertices { ids.push_back(qh_pointid(qh, vertex->point)); }
    out.resize(3, static_cast<Eigen::Index>(ids.size()));
    for (size_t k = 0; k < ids.size(); ++k) out.col(k) = points.col(ids[k]);
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (exitcode != 0) return points;
  return out;
}

Points3 inflatedCandidates(const Points3& points, const Vec3& h) {
  const Eigen::Index n = points.cols();
  // Differences below this are rounding (a held point's MINVO points, say): dropping such a
  // near-duplicate moves the set by at most eps, far below any tolerance of the planner.
  const double eps = 1e-12 * (1.0 + (n > 0 ? points.cwiseAbs().maxCoeff() : 0.0));
  std::vector<Vec3> keep;
  keep.reserve(8 * 4);
  for (int c = 0; c < 8; ++c) {
    const Vec3 s((c & 1) ? 1.0 : -1.0, (c & 2) ? 1.0 : -1.0, (c & 4) ? 1.0 : -1.0);
    for (Eigen::Index i = 0; i < n; ++i) {
      bool dominated = false;
      for (Eigen::Index j = 0; j < n && !dominated; ++j) {
        if (j == i) continue;
        const Vec3 dlt = s.cwiseProduct(points.col(j) - points.col(i));
        if ((dlt.array() >= -eps).all()) {
          // Points equal up to rounding: keep only the first of them.
          dominated = (dlt.array() > eps).any() || j < i;
        }
      }
      if (!dominated) {
        const Vec3 cand = points.col(i) + s.cwiseProduct(h);
        // Zero half-extents on some axis make corners coincide: keep one copy.
        bool dup = false;
        for (const Vec3& k : keep) dup = dup || ((k - cand).cwiseAbs().array() <= eps).all();
        if (!dup) keep.push_back(cand);
      }
    }
  }
  Points3 out(3, static_cast<Eigen::Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) out.col(k) = keep[k];
  return out;
}

Points3 inflateByBox(const Points3& points, const Vec3& h) {
  Points3 out(3, 8 * points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    for (int c = 0; c < 8; ++c) {
      const Vec3 s((c & 1) ? 1.0 : -1.0, (c & 2) ? 1.0 : -1.0, (c & 4) ? 1.0 : -1.0);
      out.col(8 * i + c) = points.col(i) + s.cwiseProduct(h);
    }
  }
  return out;
}

}  // namespace mader
