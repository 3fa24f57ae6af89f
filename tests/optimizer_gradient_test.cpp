// Finite-difference checks of every analytic gradient of the trajectory NLP: the objective,
// every constraint row of every family (separation, sphere, velocity, acceleration, workspace)
// and the
// control-point-only rows used by the alternating optimizer, for every basis.
#include <gtest/gtest.h>

#include <random>

#include "mader/bspline.hpp"
#include "mader/optimizer.hpp"
#include "test_util.hpp"

namespace mader {
namespace {

struct Fixture {
  Points3 h1, h2;
  OptimizerProblem p;
};

Fixture makeFixture(std::mt19937& rng, int num_pol, Basis basis) {
  Fixture f;
  f.h1.resize(3, 6);
  f.h2.resize(3, 5);
  for (int i = 0; i < 6; ++i) f.h1.col(i) = Vec3(2, 0, 1) + test::randomVec3(rng);
  for (int i = 0; i < 5; ++i) f.h2.col(i) = Vec3(1, 2, 1) + test::randomVec3(rng);
  OptimizerProblem& p = f.p;
  p.num_pol = num_pol;
  p.dt = test::uniform(rng, 0.2, 0.7);
  p.q0 = Vec3(0, 0, 1) + test::randomVec3(rng, -0.1, 0.1);
  p.q1 = p.q0 + test::randomVec3(rng, -0.2, 0.2);
  p.q2 = p.q1 + test::randomVec3(rng, -0.2, 0.2);
  p.goal = Vec3(3, 1, 1);
  p.center = Vec3(0.2, -0.1, 1.1);
  p.radius = 4.0;
  p.v_max = Vec3(2, 2.5, 1.5);
  p.a_max = Vec3(5, 6, 4);
  p.basis = basis;
  p.pairs = {{0, &f.h1}, {num_pol / 2, &f.h2}, {num_pol - 1, &f.h1}};
  // A floor, a ceiling and one wall for the intervals; the rest point's box adds another wall.
  p.workspace.min = Vec3(-HUGE_VAL, -1.5, 0.2);
  p.workspace.max = Vec3(4.0, HUGE_VAL, 2.5);
  p.rest_workspace = p.workspace;
  p.rest_workspace.min.x() = -3.0;
  return f;
}

TEST(OptimizerGradients, MatchCentralDifferences) {
  auto rng = test::makeRng(77);
  const int count = test::testCount(3);
  for (Basis basis : {Basis::kMinvo, Basis::kBernstein, Basis::kBSpline}) {
    for (int num_pol : {3, 4, 6}) {
      for (int it = 0; it < count; ++it) {
        Fixture f = makeFixture(rng, num_pol, basis);
        f.p.pairs = {{0, &f.h1}, {num_pol / 2, &f.h2}, {num_pol - 1, &f.h1}, {num_pol, &f.h2}};
        OptimizerOptions o;
        const TrajectoryNlp nlp(f.p, o);
        const int nv = nlp.numVariables(), nc = nlp.numConstraints(), nq = 3 * nlp.numFreePoints();
        std::vector<double> x(nv);
        for (double& v : x) v = test::uniform(rng, -2.0, 2.0);
        std::vector<double> g(nv), J(static_cast<size_t>(nc) * nv), c(nc), cp(nc), cm(nc);
        nlp.objective(x.data(), g.data());
        nlp.constraints(x.data(), c.data(), J.data());
        const int nqr = nlp.numQRows();
        std::vector<double> Jq(static_cast<size_t>(nqr) * nq), cq(nqr), cqp(nqr), cqm(nqr);
        nlp.constraintsQ(x.data(), cq.data(), Jq.data());
        const double h = 1e-6;
        for (int k = 0; k < nv; ++k) {
          std::vector<double> xp = x, xm = x;
          xp[k] += h;
          xm[k] -= h;
          const double fd = (nlp.objective(xp.data(), nullptr) - nlp.objective(xm.data(), nullptr)) / (2 * h);
          EXPECT_NEAR(g[k], fd, 1e-5 * (1.0 + std::abs(fd))) << "objective, variable " << k;
          nlp.constraints(xp.data(), cp.data(), nullptr);
          nlp.constraints(xm.data(), cm.data(), nullptr);
          for (int r = 0; r < nc; ++r) {
            const double fdc = (cp[r] - cm[r]) / (2 * h);
            ASSERT_NEAR(J[static_cast<size_t>(r) * nv + k], fdc, 1e-5 * (1.0 + std::abs(fdc)))
                << toString(basis) << " num_pol " << num_pol << " row " << r << " var " << k;
          }
          if (k < nq) {
            nlp.constraintsQ(xp.data(), cqp.data(), nullptr);
            nlp.constraintsQ(xm.data(), cqm.data(), nullptr);
            for (int r = 0; r < nqr; ++r) {
              const double fdc = (cqp[r] - cqm[r]) / (2 * h);
              ASSERT_NEAR(Jq[static_cast<size_t>(r) * nq + k], fdc, 1e-5 * (1.0 + std::abs(fdc)))
                  << "q rows: row " << r << " var " << k;
            }
          }
        }
        // The q-only rows are the own-side separation rows and every limit row of the full set.
        int rq = 0, row = 0;
        for (const SeparationPair& sp : f.p.pairs) {
          row += static_cast<int>(sp.hull->cols());
          for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(cq[rq++], c[row++]);
        }
        for (; row < nc; ++row) EXPECT_DOUBLE_EQ(cq[rq++], c[row]);
      }
    }
  }
}

// The workspace rows, evaluated independently: the basis points of each interval from the
// spline itself (ClampedBSpline::positionControlPoints), against each bounded face, in metres.
TEST(OptimizerGradients, WorkspaceRowsAreBasisPointsAgainstBoundedFaces) {
  auto rng = test::makeRng(79);
  for (Basis basis : {Basis::kMinvo, Basis::kBernstein, Basis::kBSpline}) {
    for (int num_pol : {3, 5}) {
      Fixture f = makeFixture(rng, num_pol, basis);
      const TrajectoryNlp nlp(f.p, OptimizerOptions());
      // 4 bounded faces for the intervals (4 points each), 5 for the rest point.
      ASSERT_EQ(nlp.numConstraints() - nlp.accelerationEnd(), 4 * 4 * num_pol + 5);
      std::vector<double> x(nlp.numVariables());
      for (double& v : x) v = test::uniform(rng, -3.0, 3.0);
      std::vector<double> c(nlp.numConstraints());
      nlp.constraints(x.data(), c.data(), nullptr);
      std::vector<Vec3> q;
      std::vector<Plane> planes;
      nlp.unpack(x.data(), &q, &planes);
      const ClampedBSpline s(0.0, f.p.dt, q);
      std::vector<double> expect;
      for (int face = 0; face < 6; ++face) {
        if (!f.p.workspace.bounded(face)) continue;
        const int a = face / 2;
        for (int j = 0; j < num_pol; ++j) {
          const Mat34 P = s.positionControlPoints(j, basis);
          for (int kk = 0; kk < 4; ++kk) {
            expect.push_back(face % 2 == 0 ? f.p.workspace.min[a] - P(a, kk)
                                           : P(a, kk) - f.p.workspace.max[a]);
          }
        }
      }
      const Vec3 rest = q[num_pol];  // q_{n-2}
      for (int face = 0; face < 6; ++face) {
        if (!f.p.rest_workspace.bounded(face)) continue;
        const int a = face / 2;
        expect.push_back(face % 2 == 0 ? f.p.rest_workspace.min[a] - rest[a]
                                       : rest[a] - f.p.rest_workspace.max[a]);
      }
      ASSERT_EQ(static_cast<int>(expect.size()), nlp.numConstraints() - nlp.accelerationEnd());
      for (size_t i = 0; i < expect.size(); ++i) {
        EXPECT_NEAR(c[nlp.accelerationEnd() + i], expect[i], 1e-9) << toString(basis) << " row " << i;
      }
    }
  }
  // Unbounded: no workspace rows at all.
  Fixture f = makeFixture(rng, 4, Basis::kMinvo);
  f.p.workspace = f.p.rest_workspace = Workspace::unbounded();
  const TrajectoryNlp nlp(f.p, OptimizerOptions());
  EXPECT_EQ(nlp.accelerationEnd(), nlp.numConstraints());
}

TEST(OptimizerGradients, PackUnpackRoundTrip) {
  auto rng = test::makeRng(78);
  Fixture f = makeFixture(rng, 5, Basis::kMinvo);
  f.p.pairs = {{1, &f.h1}, {3, &f.h2}};
  const TrajectoryNlp nlp(f.p, OptimizerOptions());
  std::vector<Vec3> q(8);
  q[0] = f.p.q0;
  q[1] = f.p.q1;
  q[2] = f.p.q2;
  for (int i = 3; i <= 5; ++i) q[i] = test::randomVec3(rng, -3, 3);
  q[6] = q[7] = q[5];
  std::vector<Plane> planes(2);
  for (Plane& pl : planes) {
    pl.n = test::randomVec3(rng, -2, 2);
    pl.d = test::uniform(rng, -5, 5);
  }
  const std::vector<double> x = nlp.pack(q, planes);
  std::vector<Vec3> q2;
  std::vector<Plane> planes2;
  nlp.unpack(x.data(), &q2, &planes2);
  for (int i = 0; i < 8; ++i) EXPECT_LT((q2[i] - q[i]).norm(), 1e-12) << i;
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT((planes2[k].n - planes[k].n).norm(), 1e-12);
    EXPECT_NEAR(planes2[k].d, planes[k].d, 1e-12);
  }
}

}  // namespace
}  // namespace mader
