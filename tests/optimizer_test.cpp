// The trajectory NLP: analytic gradient and Jacobian against central finite differences for
// every basis and several sizes, constraint values against an independent recomputation from
// the spline (per family), pack/unpack, the control-point-only rows, and a few end-to-end
// optimizations checked densely on the resulting spline.
#include "mader/optimizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "mader/basis.hpp"
#include "mader/bspline.hpp"
#include "mader/enclosure.hpp"
#include "mader/separator.hpp"
#include "test_util.hpp"

namespace mader::test {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// A random problem with `num_pairs` separation pairs; the hulls live in `hulls` (a deque, so
// that the pointers stay valid while it grows) and must outlive every Nlp built from it.
OptimizerProblem randomProblem(std::mt19937& rng, int num_pol, Basis basis, int num_pairs,
                               std::deque<Points3>* hulls) {
  OptimizerProblem p;
  p.num_pol = num_pol;
  p.dt = uniform(rng, 0.2, 1.0);
  p.center = randomVec3(rng, -5.0, 5.0);
  p.radius = uniform(rng, 2.0, 6.0);
  const Vec3 start = p.center + randomVec3(rng, -0.5, 0.5);
  initialControlPoints(start, randomVec3(rng, -1.0, 1.0), randomVec3(rng, -2.0, 2.0), p.dt, &p.q0,
                       &p.q1, &p.q2);
  p.goal = p.center + 0.5 * p.radius * randomUnitVec3(rng);
  p.v_max = randomVec3(rng, 1.0, 4.0);
  p.a_max = randomVec3(rng, 2.0, 20.0);
  p.basis = basis;
  p.omega = uniform(rng, 1.0, 1000.0);
  for (int k = 0; k < num_pairs; ++k) {
    const int m = 4 + static_cast<int>(rng() % 8);
    Points3 H(3, m);
    const Vec3 o = p.center + randomVec3(rng, -3.0, 3.0);
    for (int i = 0; i < m; ++i) H.col(i) = o + randomVec3(rng, -0.5, 0.5);
    hulls->push_back(H);
    SeparationPair sp;
    sp.interval = static_cast<int>(rng() % num_pol);
    sp.hull = &hulls->back();
    p.pairs.push_back(sp);
  }
  return p;
}

std::vector<double> randomX(std::mt19937& rng, const TrajectoryNlp& nlp) {
  std::vector<double> x(nlp.numVariables());
  for (int i = 0; i < nlp.numVariables(); ++i) {
    x[i] = i < 3 * nlp.numFreePoints() ? uniform(rng, -3.0, 3.0) : uniform(rng, -2.0, 2.0);
  }
  return x;
}

struct Case {
  int num_pol;
  Basis basis;
  int num_pairs;
};

std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (int num_pol : {3, 4, 6}) {
    for (Basis b : {Basis::kMinvo, Basis::kBernstein, Basis::kBSpline}) {
      for (int pairs : {0, 1, 3}) cases.push_back({num_pol, b, pairs});
    }
  }
  return cases;
}

std::string label(const Case& c) {
  return std::string(toString(c.basis)) + " num_pol " + std::to_string(c.num_pol) + " pairs " +
         std::to_string(c.num_pairs);
}

// Central differences with h = 1e-6 against the analytic gradient and Jacobian. The allowed
// error is relative (1e-5) plus the rounding of the differenced values.
TEST(TrajectoryNlp, GradientAndJacobianMatchFiniteDifferences) {
  auto rng = makeRng(1);
  const int count = testCount(3);
  const double h = 1e-6;
  for (const Case& cs : allCases()) {
    SCOPED_TRACE(label(cs));
    for (int it = 0; it < count; ++it) {
      std::deque<Points3> hulls;
      const OptimizerProblem p = randomProblem(rng, cs.num_pol, cs.basis, cs.num_pairs, &hulls);
      const TrajectoryNlp nlp(p, OptimizerOptions());
      const int nv = nlp.numVariables(), nc = nlp.numConstraints();
      ASSERT_EQ(nv, 3 * (cs.num_pol - 2) + 4 * cs.num_pairs);
      std::vector<double> x = randomX(rng, nlp);
      std::vector<double> grad(nv), c(nc), jac(static_cast<size_t>(nc) * nv);
      const double f = nlp.objective(x.data(), grad.data());
      EXPECT_DOUBLE_EQ(f, nlp.objective(x.data(), nullptr));
      nlp.constraints(x.data(), c.data(), jac.data());
      std::vector<double> cp(nc), cm(nc), c_nojac(nc);
      nlp.constraints(x.data(), c_nojac.data(), nullptr);
      EXPECT_EQ(c, c_nojac);
      for (int i = 0; i < nv; ++i) {
        std::vector<double> xp = x, xm = x;
        xp[i] += h;
        xm[i] -= h;
        const double fp = nlp.objective(xp.data(), nullptr), fm = nlp.objective(xm.data(), nullptr);
        const double fd = (fp - fm) / (2.0 * h);
        EXPECT_NEAR(grad[i], fd, 1e-5 * std::max(1.0, std::abs(fd)) + 4.0 * kEps * std::abs(f) / h)
            << "objective, variable " << i;
        nlp.constraints(xp.data(), cp.data(), nullptr);
        nlp.constraints(xm.data(), cm.data(), nullptr);
        for (int r = 0; r < nc; ++r) {
          const double fdr = (cp[r] - cm[r]) / (2.0 * h);
          const double an = jac[static_cast<size_t>(r) * nv + i];
          EXPECT_NEAR(an, fdr,
                      1e-5 * std::max(1.0, std::abs(fdr)) + 4.0 * kEps * std::abs(c[r]) / h)
              << "constraint row " << r << ", variable " << i;
        }
      }
    }
  }
}

void expectSameMultiset(std::vector<double> a, std::vector<double> b, double tol,
                        const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i], b[i], tol * (1.0 + std::abs(b[i]))) << what << " sorted entry " << i;
  }
}

// The constraint values, family by family, against a recomputation from the unpacked control
// points and planes with ClampedBSpline (original, uncentred coordinates).
TEST(TrajectoryNlp, ConstraintValuesMatchTheirDefinitions) {
  auto rng = makeRng(2);
  const int count = testCount(2);
  for (const Case& cs : allCases()) {
    SCOPED_TRACE(label(cs));
    for (int it = 0; it < count; ++it) {
      std::deque<Points3> hulls;
      const OptimizerProblem p = randomProblem(rng, cs.num_pol, cs.basis, cs.num_pairs, &hulls);
      const OptimizerOptions o;
      const TrajectoryNlp nlp(p, o);
      const std::vector<double> x = randomX(rng, nlp);
      std::vector<double> c(nlp.numConstraints());
      nlp.constraints(x.data(), c.data(), nullptr);
      std::vector<Vec3> q;
      std::vector<Plane> planes;
      nlp.unpack(x.data(), &q, &planes);
      const ClampedBSpline s(0.0, p.dt, q);
      const int n = p.num_pol + 2;

      std::vector<double> sep, sphere, vel, acc;
      int hull_rows = 0;
      for (size_t k = 0; k < p.pairs.size(); ++k) {
        const Plane& pl = planes[k];
        const Points3& H = *p.pairs[k].hull;
        hull_rows += static_cast<int>(H.cols());
        for (Eigen::Index i = 0; i < H.cols(); ++i) sep.push_back(1.0 - pl.n.dot(H.col(i)) - pl.d);
        const Mat34 P = s.positionControlPoints(p.pairs[k].interval, p.basis);
        for (int kk = 0; kk < 4; ++kk) sep.push_back(pl.n.dot(P.col(kk)) + pl.d + 1.0);
      }
      const double r2 = p.radius * p.radius;
      const Vec3 vmax = p.v_max * (1.0 - o.limit_margin), amax = p.a_max * (1.0 - o.limit_margin);
      for (int j = 0; j < p.num_pol; ++j) {
        const Mat34 P = s.positionControlPoints(j, p.basis);
        for (int kk = 0; kk < 4; ++kk)
          sphere.push_back(((P.col(kk) - p.center).squaredNorm() - r2) / r2);
        const Mat33 V = s.velocityControlPoints(j, p.basis);
        for (int kk = 0; kk < 3; ++kk) {
          for (int a = 0; a < 3; ++a) {
            vel.push_back(V(a, kk) / vmax[a] - 1.0);
            vel.push_back(-V(a, kk) / vmax[a] - 1.0);
          }
        }
      }
      const std::vector<Vec3> ak = s.accelerationControlPoints();
      for (int k = 1; k <= n - 2; ++k) {
        for (int a = 0; a < 3; ++a) {
          acc.push_back(ak[k][a] / amax[a] - 1.0);
          acc.push_back(-ak[k][a] / amax[a] - 1.0);
        }
      }
      ASSERT_EQ(nlp.sepEnd(), hull_rows + 4 * cs.num_pairs);
      ASSERT_EQ(nlp.sphereEnd() - nlp.sepEnd(), 4 * p.num_pol);
      ASSERT_EQ(nlp.velocityEnd() - nlp.sphereEnd(), 18 * p.num_pol);
      ASSERT_EQ(nlp.numConstraints() - nlp.velocityEnd(), 6 * (n - 2));
      auto slice = [&](int a, int b) { return std::vector<double>(c.begin() + a, c.begin() + b); };
      expectSameMultiset(slice(0, nlp.sepEnd()), sep, 1e-9, "separation");
      expectSameMultiset(slice(nlp.sepEnd(), nlp.sphereEnd()), sphere, 1e-9, "sphere");
      expectSameMultiset(slice(nlp.sphereEnd(), nlp.velocityEnd()), vel, 1e-9, "velocity");
      expectSameMultiset(slice(nlp.velocityEnd(), nlp.numConstraints()), acc, 1e-9, "acceleration");
      double worst = 0.0;
      for (double v : c) worst = std::max(worst, v);
      EXPECT_DOUBLE_EQ(nlp.maxViolation(x.data()), worst);
    }
  }
}

// The objective is (a fixed multiple of) the sum of squared jerks of the intervals plus
// omega ||q_{n-2} - g||^2; the multiple is the same at every point.
TEST(TrajectoryNlp, ObjectiveIsJerkPlusGoalTerm) {
  auto rng = makeRng(3);
  for (const Case& cs : allCases()) {
    if (cs.num_pairs != 1) continue;
    SCOPED_TRACE(label(cs));
    std::deque<Points3> hulls;
    const OptimizerProblem p = randomProblem(rng, cs.num_pol, cs.basis, cs.num_pairs, &hulls);
    const TrajectoryNlp nlp(p, OptimizerOptions());
    double ratio0 = -1.0;
    for (int it = 0; it < 4; ++it) {
      const std::vector<double> x = randomX(rng, nlp);
      std::vector<Vec3> q;
      std::vector<Plane> planes;
      nlp.unpack(x.data(), &q, &planes);
      const ClampedBSpline s(0.0, p.dt, q);
      double jerk2 = 0.0;
      for (int j = 0; j < p.num_pol; ++j) jerk2 += s.evalDeBoor((j + 0.5) * p.dt, 3).squaredNorm();
      const double goal_term = p.omega * (q[p.num_pol] - p.goal).squaredNorm();
      const double ratio = (nlp.objective(x.data(), nullptr) - goal_term) / jerk2;
      EXPECT_GT(ratio, 0.0);
      if (ratio0 < 0.0) ratio0 = ratio;
      EXPECT_NEAR(ratio, ratio0, 1e-8 * ratio0);
    }
  }
}

TEST(TrajectoryNlp, PackUnpackRoundTrip) {
  auto rng = makeRng(4);
  for (const Case& cs : allCases()) {
    SCOPED_TRACE(label(cs));
    std::deque<Points3> hulls;
    OptimizerProblem p = randomProblem(rng, cs.num_pol, cs.basis, cs.num_pairs, &hulls);
    p.center = randomVec3(rng, 5.0, 50.0);  // far from the origin
    const TrajectoryNlp nlp(p, OptimizerOptions());
    const int n = p.num_pol + 2;
    std::vector<Vec3> q(n + 1);
    q[0] = p.q0;
    q[1] = p.q1;
    q[2] = p.q2;
    for (int i = 3; i <= n - 2; ++i) q[i] = randomVec3(rng, -10.0, 10.0);
    q[n - 1] = q[n - 2];
    q[n] = q[n - 2];
    std::vector<Plane> planes(p.pairs.size());
    for (Plane& pl : planes) {
      pl.n = randomVec3(rng, -3.0, 3.0);
      pl.d = uniform(rng, -20.0, 20.0);
    }
    const std::vector<double> x = nlp.pack(q, planes);
    ASSERT_EQ(static_cast<int>(x.size()), nlp.numVariables());
    std::vector<Vec3> q2;
    std::vector<Plane> planes2;
    nlp.unpack(x.data(), &q2, &planes2);
    ASSERT_EQ(q2.size(), q.size());
    ASSERT_EQ(planes2.size(), planes.size());
    for (size_t i = 0; i < q.size(); ++i) EXPECT_LT((q2[i] - q[i]).norm(), 1e-12) << "q_" << i;
    for (size_t k = 0; k < planes.size(); ++k) {
      EXPECT_LT((planes2[k].n - planes[k].n).norm(), 1e-12);
      EXPECT_NEAR(planes2[k].d, planes[k].d, 1e-12 * (1.0 + std::abs(planes[k].d)));
    }
    // The fixed points come from the problem and the last three coincide, whatever x holds.
    const std::vector<double> xr = randomX(rng, nlp);
    nlp.unpack(xr.data(), &q2, &planes2);
    const double tol = 1e-14 * (1.0 + p.center.norm());  // one rounding of the centring
    EXPECT_LT((q2[0] - p.q0).norm(), tol);
    EXPECT_LT((q2[1] - p.q1).norm(), tol);
    EXPECT_LT((q2[2] - p.q2).norm(), tol);
    EXPECT_EQ(q2[n - 1], q2[n - 2]);
    EXPECT_EQ(q2[n], q2[n - 2]);
  }
}

// constraintsQ: the own-side separation rows (4 per pair) and every other row that depends on
// the control points, with the Jacobian over the control-point variables only.
TEST(TrajectoryNlp, ControlPointRowsMatchTheFullConstraints) {
  auto rng = makeRng(5);
  const double h = 1e-6;
  for (const Case& cs : allCases()) {
    SCOPED_TRACE(label(cs));
    std::deque<Points3> hulls;
    const OptimizerProblem p = randomProblem(rng, cs.num_pol, cs.basis, cs.num_pairs, &hulls);
    const TrajectoryNlp nlp(p, OptimizerOptions());
    const int nv = nlp.numVariables(), nq = 3 * nlp.numFreePoints(), nr = nlp.numQRows();
    ASSERT_EQ(nr, 4 * cs.num_pairs + nlp.numConstraints() - nlp.sepEnd());
    const std::vector<double> x = randomX(rng, nlp);
    std::vector<double> c(nlp.numConstraints()),
        jac(static_cast<size_t>(nlp.numConstraints()) * nv);
    nlp.constraints(x.data(), c.data(), jac.data());
    std::vector<double> cq(nr), jq(static_cast<size_t>(nr) * nq);
    nlp.constraintsQ(x.data(), cq.data(), jq.data());
    // Own-side rows of pair k: n.P + d + 1 with P the basis points of its interval.
    std::vector<Vec3> q;
    std::vector<Plane> planes;
    nlp.unpack(x.data(), &q, &planes);
    const ClampedBSpline s(0.0, p.dt, q);
    for (int k = 0; k < cs.num_pairs; ++k) {
      const Mat34 P = s.positionControlPoints(p.pairs[k].interval, p.basis);
      std::vector<double> own;
      for (int kk = 0; kk < 4; ++kk) own.push_back(planes[k].n.dot(P.col(kk)) + planes[k].d + 1.0);
      expectSameMultiset(std::vector<double>(cq.begin() + 4 * k, cq.begin() + 4 * k + 4), own, 1e-9,
                         "own-side rows of pair " + std::to_string(k));
    }
    // The rest is the full vector from sepEnd() on, with the Jacobian's first nq columns.
    for (int r = 4 * cs.num_pairs; r < nr; ++r) {
      const int fr = nlp.sepEnd() + r - 4 * cs.num_pairs;
      EXPECT_DOUBLE_EQ(cq[r], c[fr]) << "row " << r;
      for (int i = 0; i < nq; ++i) {
        EXPECT_DOUBLE_EQ(jq[static_cast<size_t>(r) * nq + i],
                         jac[static_cast<size_t>(fr) * nv + i]);
      }
    }
    // Finite differences over the control-point variables for every row.
    std::vector<double> cp(nr), cm(nr);
    for (int i = 0; i < nq; ++i) {
      std::vector<double> xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      nlp.constraintsQ(xp.data(), cp.data(), nullptr);
      nlp.constraintsQ(xm.data(), cm.data(), nullptr);
      for (int r = 0; r < nr; ++r) {
        const double fd = (cp[r] - cm[r]) / (2.0 * h);
        EXPECT_NEAR(jq[static_cast<size_t>(r) * nq + i], fd,
                    1e-5 * std::max(1.0, std::abs(fd)) + 4.0 * kEps * std::abs(cq[r]) / h)
            << "row " << r << " variable " << i;
      }
    }
  }
}

// The sphere rows' affine maps give the sphere rows of constraintsQ, values and Jacobian.
TEST(TrajectoryNlp, SphereVertexMapsGiveTheSphereRows) {
  auto rng = makeRng(6);
  for (const Case& cs : allCases()) {
    SCOPED_TRACE(label(cs));
    std::deque<Points3> hulls;
    const OptimizerProblem p = randomProblem(rng, cs.num_pol, cs.basis, cs.num_pairs, &hulls);
    const TrajectoryNlp nlp(p, OptimizerOptions());
    const int nf = nlp.numFreePoints(), nq = 3 * nf, nr = nlp.numQRows();
    const std::vector<double> x = randomX(rng, nlp);
    std::vector<double> cq(nr), jq(static_cast<size_t>(nr) * nq);
    nlp.constraintsQ(x.data(), cq.data(), jq.data());
    Eigen::MatrixXd coef;
    std::vector<Vec3> fixed;
    nlp.sphereVertexMaps(&coef, &fixed);
    ASSERT_EQ(coef.rows(), 4 * p.num_pol);
    ASSERT_EQ(coef.cols(), nf);
    ASSERT_EQ(static_cast<int>(fixed.size()), 4 * p.num_pol);
    const double r2 = nlp.sphereRadius() * nlp.sphereRadius();
    for (int k = 0; k < 4 * p.num_pol; ++k) {
      Vec3 v = fixed[k];
      for (int b = 0; b < nf; ++b) v += coef(k, b) * Vec3(x[3 * b], x[3 * b + 1], x[3 * b + 2]);
      const int r = nlp.sphereBeginQ() + k;
      EXPECT_NEAR((v.squaredNorm() - r2) / r2, cq[r], 1e-12 * std::max(1.0, std::abs(cq[r])))
          << "row " << k;
      for (int b = 0; b < nf; ++b)
        for (int a = 0; a < 3; ++a)
          EXPECT_NEAR(2.0 * v[a] * coef(k, b) / r2, jq[static_cast<size_t>(r) * nq + 3 * b + a],
                      1e-12)
              << "row " << k << " point " << b << " axis " << a;
    }
  }
}

// Dense checks of a result on its spline: start state, end at rest, nominal limits, sphere.
void expectDenselyFeasible(const OptimizerProblem& p, const OptimizerResult& res) {
  const int n = p.num_pol + 2;
  ASSERT_EQ(static_cast<int>(res.q.size()), n + 1);
  const double tol = 1e-14 * (1.0 + p.center.norm());
  EXPECT_LT((res.q[0] - p.q0).norm(), tol);
  EXPECT_LT((res.q[1] - p.q1).norm(), tol);
  EXPECT_LT((res.q[2] - p.q2).norm(), tol);
  EXPECT_LT((res.q[n - 1] - res.q[n - 2]).norm(), 1e-12);
  EXPECT_LT((res.q[n] - res.q[n - 2]).norm(), 1e-12);
  const ClampedBSpline s(0.0, p.dt, res.q);
  Vec3 vpeak = Vec3::Zero(), apeak = Vec3::Zero();
  double rpeak = 0.0;
  for (double t = 0.0; t <= s.endTime() + 1e-12; t += 1e-3) {
    vpeak = vpeak.cwiseMax(s.evalDeBoor(t, 1).cwiseAbs());
    apeak = apeak.cwiseMax(s.evalDeBoor(t, 2).cwiseAbs());
    rpeak = std::max(rpeak, (s.evalDeBoor(t) - p.center).norm());
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(vpeak[a], p.v_max[a] * (1.0 + 1e-9)) << "axis " << a;
    EXPECT_LE(apeak[a], p.a_max[a] * (1.0 + 1e-9)) << "axis " << a;
  }
  EXPECT_LE(rpeak, p.radius * 1.001);
  EXPECT_LT(s.evalDeBoor(s.endTime(), 1).norm(), 1e-9);
}

std::vector<Vec3> straightGuess(const OptimizerProblem& p) {
  const int n = p.num_pol + 2;
  std::vector<Vec3> q(n + 1);
  q[0] = p.q0;
  q[1] = p.q1;
  q[2] = p.q2;
  for (int i = 3; i <= n; ++i) {
    const double s = std::min(1.0, static_cast<double>(i - 2) / (n - 4));
    q[i] = p.q2 + s * (p.goal - p.q2);
  }
  return q;
}

const std::vector<OptimizerKind>& kKinds = allOptimizers();

// num_pol intervals of dt from `start` at velocity v0 (no acceleration) to the goal
// start + ahead, inside the sphere of radius 4 about the start, with limits v_max and a_max.
OptimizerProblem straightAheadProblem(int num_pol, double dt, const Vec3& start, const Vec3& v0,
                                      const Vec3& ahead, const Vec3& v_max, const Vec3& a_max) {
  OptimizerProblem p;
  p.num_pol = num_pol;
  p.dt = dt;
  initialControlPoints(start, v0, Vec3::Zero(), p.dt, &p.q0, &p.q1, &p.q2);
  p.goal = start + ahead;
  p.center = start;
  p.radius = 4.0;
  p.v_max = v_max;
  p.a_max = a_max;
  return p;
}

// From (0, 0, 1) at 0.5 m/s along x, the goal 3.5 m ahead, 5 intervals of 0.6 s.
OptimizerProblem movingStartProblem() {
  return straightAheadProblem(5, 0.6, Vec3(0.0, 0.0, 1.0), Vec3(0.5, 0.0, 0.0), Vec3(3.5, 0.0, 0.0),
                              Vec3(3.0, 3.0, 3.0), Vec3(10.0, 10.0, 10.0));
}

// The objective is quadratic in the free control points, the same on every axis: its Hessian is
// the change of its gradient per unit step of one coordinate (exact up to rounding), and a step
// on one axis does not change the gradient on another.
TEST(TrajectoryNlp, ObjectiveHessianIsTheGradientsChangePerStep) {
  auto rng = makeRng(31);
  for (int it = 0; it < testCount(20); ++it) {
    std::deque<Points3> hulls;
    const OptimizerProblem p = randomProblem(rng, 3 + static_cast<int>(rng() % 5), Basis::kMinvo, 0, &hulls);
    const TrajectoryNlp nlp(p, OptimizerOptions());
    const Eigen::MatrixXd h = nlp.objectiveHessianAxis();
    const int nf = nlp.numFreePoints();
    ASSERT_EQ(h.rows(), nf);
    ASSERT_EQ(h.cols(), nf);
    std::vector<double> x(nlp.numVariables());
    for (double& v : x) v = uniform(rng, -2.0, 2.0);
    std::vector<double> g0(x.size()), g1(x.size());
    nlp.objective(x.data(), g0.data());
    const double step = 0.5;
    for (int b = 0; b < nf; ++b) {
      for (int a = 0; a < 3; ++a) {
        std::vector<double> y = x;
        y[3 * b + a] += step;
        nlp.objective(y.data(), g1.data());
        for (int c = 0; c < nf; ++c) {
          for (int a2 = 0; a2 < 3; ++a2) {
            const double dg = (g1[3 * c + a2] - g0[3 * c + a2]) / step;
            const double want = a2 == a ? h(c, b) : 0.0;
            EXPECT_NEAR(dg, want, 1e-7 * (1.0 + h.cwiseAbs().maxCoeff())) << "b " << b << " a " << a << " c " << c;
          }
        }
      }
    }
    EXPECT_TRUE((h - h.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * h.cwiseAbs().maxCoeff());
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(h).info(), Eigen::Success);
  }
}

// A random problem with num_pol intervals and no pairs, drawn in this order: v_max, a_max, the
// start (the sphere's centre, radius 4), a goal at a distance in [d_min, d_max] (m), and the start
// velocity and acceleration; dt gives the plan slack * distance / min(v_max) + extra_s seconds.
OptimizerProblem randomReachProblem(std::mt19937& rng, int num_pol, double d_min, double d_max,
                                    double slack, double extra_s) {
  OptimizerProblem p;
  p.num_pol = num_pol;
  p.v_max = randomVec3(rng, 1.5, 4.0);
  p.a_max = randomVec3(rng, 3.0, 20.0);
  const Vec3 start = randomVec3(rng, -5.0, 5.0);
  p.center = start;
  p.radius = 4.0;
  p.goal = start + uniform(rng, d_min, d_max) * randomUnitVec3(rng);
  p.dt = (slack * (p.goal - start).norm() / p.v_max.minCoeff() + extra_s) / p.num_pol;
  initialControlPoints(start, randomVec3(rng, -0.5, 0.5), randomVec3(rng, -1.0, 1.0), p.dt, &p.q0,
                       &p.q1, &p.q2);
  return p;
}

// One round of either alternation solves the same convex problem (the control points with the
// planes of the start fixed): both must end at its minimum, found by two different methods.
// One round of each alternation on the same convex step (the planes fixed), with `boxes`
// obstacle boxes around the way (every interval paired with every box); the ratios of
// alt-auglag-mma's cost to alt-slsqp's into `ratios`, sorted.
void sameConvexStepRatios(unsigned seed, int boxes, std::vector<double>* out) {
  auto rng = makeRng(seed);
  std::vector<double>& ratios = *out;
  for (int it = 0; it < testCount(40); ++it) {
    SCOPED_TRACE(::testing::Message() << "case " << it);
    const int num_pol = 4 + static_cast<int>(rng() % 3);
    OptimizerProblem p = randomReachProblem(rng, num_pol, 2.0, 3.5, 1.0, 0.3);
    const Vec3 start = p.center;
    std::deque<Points3> hulls;
    for (int k = 0; k < boxes; ++k) {
      Box box;
      if (k == 0) {  // the first box near the middle of the way
        box.center = start + 0.5 * (p.goal - start) + randomVec3(rng, -0.6, 0.6);
      } else {  // the others around the way, clear of the start
        do {
          box.center = start + uniform(rng, 0.3, 1.0) * (p.goal - start) + randomVec3(rng, -1.5, 1.5);
        } while ((box.center - start).norm() < 1.0);
      }
      box.half_extent = randomVec3(rng, 0.1, 0.3);
      hulls.push_back(boxEnclosure(box, Vec3::Constant(0.1)));
      for (int j = 0; j < p.num_pol; ++j) p.pairs.push_back({j, &hulls.back()});
    }
    // A feasible start: the slow path that stays at the start (every row holds there when the
    // box is away from it), with planes from the LP.
    std::vector<Vec3> q(p.num_pol + 3, p.q2);
    q[0] = p.q0;
    q[1] = p.q1;
    const ClampedBSpline s0(0.0, p.dt, q);
    SeparatorLP lp;
    std::vector<Plane> planes(p.pairs.size());
    bool separable = true;
    for (size_t k = 0; k < p.pairs.size(); ++k)
      separable = separable && lp.separate(*p.pairs[k].hull, s0.positionControlPoints(p.pairs[k].interval, p.basis), &planes[k]);
    if (!separable) continue;
    OptimizerOptions o;
    o.alternating_rounds = 1;
    o.alternating_evaluations = 1000;
    o.max_evaluations = 100000;
    o.local_max_evaluations = 200;
    {
      const TrajectoryNlp nlp(p, o);
      if (nlp.maxViolation(nlp.pack(q, planes).data()) > o.feasibility_tol) continue;  // infeasible start
    }
    o.kind = OptimizerKind::kAlternating;
    const OptimizerResult a = optimizeTrajectory(p, q, planes, o, 10.0);
    o.kind = OptimizerKind::kAlternatingAuglagMma;
    const OptimizerResult b = optimizeTrajectory(p, q, planes, o, 10.0);
    ASSERT_TRUE(a.feasible) << a.message;
    ASSERT_TRUE(b.feasible) << b.message;
    EXPECT_FALSE(b.timed_out);
    // A feasible point of a convex problem cannot end below its minimum (SLSQP's, within the
    // tolerances); the augmented Lagrangian's subproblems are solved inexactly (MMA within its
    // evaluation cap), so it may end above it: the median and the 90th percentile are bounded
    // below, the largest is reported.
    EXPECT_GE(b.cost, a.cost * (1.0 - 2e-3)) << "alt-slsqp " << a.cost << ", alt-auglag-mma " << b.cost;
    ratios.push_back(b.cost / a.cost);
    expectDenselyFeasible(p, b);
  }
  std::sort(ratios.begin(), ratios.end());
}

void expectSameConvexStep(unsigned seed, int boxes) {
  std::vector<double> ratios;
  sameConvexStepRatios(seed, boxes, &ratios);
  if (::testing::Test::HasFatalFailure()) return;
  ASSERT_GE(static_cast<int>(ratios.size()), testCount(40) / 2);
  const double median = ratios[ratios.size() / 2];
  EXPECT_LE(median, 1.03) << "median ratio over " << ratios.size() << " steps";
  EXPECT_LE(ratios[ratios.size() * 9 / 10], 1.2) << "90th percentile over " << ratios.size() << " steps";
  std::printf("one convex step, %d boxes, alt-auglag-mma / alt-slsqp cost: median %.4f, max %.4f (%zu steps)\n",
              boxes, median, ratios.back(), ratios.size());
}

TEST(OptimizeTrajectory, BothAlternationsSolveTheSameConvexStep) { expectSameConvexStep(32, 1); }

// The same with hundreds of rows, most of them far from the answer: the augmented Lagrangian
// leaves the rows that cannot reach its penalty out of each evaluation.
TEST(OptimizeTrajectory, BothAlternationsSolveTheSameConvexStepAmongManyBoxes) {
  expectSameConvexStep(33, 16);
}

// The trace: off by default; on, one line per outer iteration of each round's augmented
// Lagrangian with its penalty, rounds in order, and the best cost seen is the result's.
TEST(OptimizeTrajectory, TraceFollowsTheAugmentedLagrangian) {
  const OptimizerProblem p = movingStartProblem();
  const std::vector<Vec3> q = straightGuess(p);
  OptimizerOptions o;
  o.kind = OptimizerKind::kAlternatingAuglagMma;
  EXPECT_TRUE(optimizeTrajectory(p, q, {}, o, 2.0).trace.empty());
  o.trace = true;
  const OptimizerResult r = optimizeTrajectory(p, q, {}, o, 2.0);
  ASSERT_TRUE(r.feasible) << r.message;
  ASSERT_FALSE(r.trace.empty());
  double best = HUGE_VAL;
  for (size_t i = 0; i < r.trace.size(); ++i) {
    const OptimizerTraceLine& l = r.trace[i];
    EXPECT_GE(l.rho, 1e3);
    EXPECT_GE(l.outer, 1);
    if (i > 0) {
      EXPECT_GE(l.round, r.trace[i - 1].round);
      if (l.round == r.trace[i - 1].round) {
        EXPECT_EQ(l.outer, r.trace[i - 1].outer + 1);
        EXPECT_GE(l.evaluations, r.trace[i - 1].evaluations);
        EXPECT_GE(l.rho, r.trace[i - 1].rho);
      }
    }
    if (l.max_violation <= o.feasibility_tol) best = std::min(best, l.cost);
  }
  EXPECT_LE(r.cost, best * (1.0 + 1e-9));
}

// No obstacles, from rest, goal 3 m away inside the sphere: feasible, ends near the goal.
TEST(OptimizeTrajectory, FreeSpaceReachesTheGoal) {
  for (OptimizerKind kind : kKinds) {
    for (int num_pol : {4, 6}) {
      SCOPED_TRACE(::testing::Message() << toString(kind) << " num_pol " << num_pol);
      const OptimizerProblem p =
          straightAheadProblem(num_pol, 2.5 / num_pol, Vec3(1.0, -2.0, 1.0), Vec3::Zero(),
                               Vec3(3.0, 0.0, 0.0), Vec3(3.5, 3.5, 3.5), Vec3(20.0, 20.0, 9.6));
      OptimizerOptions o;
      o.kind = kind;
      const OptimizerResult res = optimizeTrajectory(p, straightGuess(p), {}, o, 2.0);
      EXPECT_TRUE(res.feasible) << res.message;
      EXPECT_LE(res.max_violation, o.feasibility_tol);
      EXPECT_LT((res.q[num_pol] - p.goal).norm(), 0.1)
          << "q_{n-2} = " << res.q[num_pol].transpose();
      expectDenselyFeasible(p, res);
    }
  }
}

// One box beside the straight path, in every interval: a feasible result stays out of the
// box at every instant (checked on the spline, without planes), and its planes separate.
TEST(OptimizeTrajectory, StaysOutOfAnObstacleBox) {
  for (OptimizerKind kind : kKinds) {
    SCOPED_TRACE(toString(kind));
    OptimizerProblem p = movingStartProblem();
    Box box;
    box.center = Vec3(1.8, 0.45, 1.0);
    box.half_extent = Vec3(0.3, 0.2, 0.3);
    const Vec3 own(0.1, 0.1, 0.1);
    const Points3 hull = boxEnclosure(box, own);
    for (int j = 0; j < p.num_pol; ++j) p.pairs.push_back({j, &hull});
    // Initial guess: the straight line, pushed to y < 0 near the box, with planes from the LP.
    std::vector<Vec3> q = straightGuess(p);
    for (size_t i = 3; i < q.size(); ++i) q[i].y() -= 0.4;
    const ClampedBSpline s0(0.0, p.dt, q);
    SeparatorLP lp;
    std::vector<Plane> planes(p.pairs.size());
    for (int j = 0; j < p.num_pol; ++j) {
      ASSERT_TRUE(lp.separate(hull, s0.positionControlPoints(j, p.basis), &planes[j])) << j;
    }
    OptimizerOptions o;
    o.kind = kind;
    const OptimizerResult res = optimizeTrajectory(p, q, planes, o, 2.0);
    ASSERT_TRUE(res.feasible) << res.message;
    expectDenselyFeasible(p, res);
    const ClampedBSpline s(0.0, p.dt, res.q);
    const Vec3 reach = box.half_extent + own;
    double closest = 1e300;
    for (double t = 0.0; t <= s.endTime(); t += 1e-3) {
      const Vec3 d = (s.evalDeBoor(t) - box.center).cwiseAbs() - reach;
      closest = std::min(closest, d.maxCoeff());
      const int j = std::min(s.intervalAt(t), p.num_pol - 1);
      EXPECT_LE(res.planes[j].n.dot(s.evalDeBoor(t)) + res.planes[j].d, -1.0 + o.feasibility_tol)
          << "t " << t;
    }
    EXPECT_GT(closest, 0.0) << "the box is entered";
    for (int j = 0; j < p.num_pol; ++j) {
      for (int c = 0; c < 8; ++c) {
        EXPECT_GE(res.planes[j].n.dot(hull.col(c)) + res.planes[j].d, 1.0 - o.feasibility_tol);
      }
    }
  }
}

// Random problems (start in motion, boxes near the straight path, every interval paired with
// every box): whenever a result is reported feasible, it holds on the spline densely.
TEST(OptimizeTrajectory, FeasibleResultsHoldDensely) {
  auto rng = makeRng(6);
  const int count = testCount(3);
  int feasible = 0, runs = 0;
  for (int it = 0; it < count; ++it) {
    for (OptimizerKind kind : kKinds) {
      SCOPED_TRACE(::testing::Message() << "case " << it << " " << toString(kind));
      const int num_pol = 3 + static_cast<int>(rng() % 4);
      OptimizerProblem p = randomReachProblem(rng, num_pol, 1.5, 3.0, 2.0, 0.5);
      p.basis = it % 3 == 0 ? Basis::kMinvo : it % 3 == 1 ? Basis::kBernstein : Basis::kBSpline;
      const Vec3 start = p.center;
      std::deque<Points3> hulls;
      const int boxes = static_cast<int>(rng() % 3);
      for (int b = 0; b < boxes; ++b) {
        Box box;
        box.center = start + uniform(rng, 0.3, 0.7) * (p.goal - start) + randomVec3(rng, -0.8, 0.8);
        box.half_extent = randomVec3(rng, 0.1, 0.3);
        hulls.push_back(boxEnclosure(box, Vec3::Constant(0.1)));
        for (int j = 0; j < p.num_pol; ++j) p.pairs.push_back({j, &hulls.back()});
      }
      const std::vector<Vec3> q = straightGuess(p);
      const ClampedBSpline s0(0.0, p.dt, q);
      SeparatorLP lp;
      std::vector<Plane> planes(p.pairs.size());
      for (size_t k = 0; k < p.pairs.size(); ++k) {
        lp.separate(*p.pairs[k].hull, s0.positionControlPoints(p.pairs[k].interval, p.basis),
                    &planes[k]);
      }
      OptimizerOptions o;
      o.kind = kind;
      const OptimizerResult res = optimizeTrajectory(p, q, planes, o, 0.5);
      ++runs;
      ASSERT_EQ(static_cast<int>(res.q.size()), p.num_pol + 3);
      if (!res.feasible) continue;
      ++feasible;
      EXPECT_LE(res.max_violation, o.feasibility_tol);
      expectDenselyFeasible(p, res);
      // Separation, on the spline itself: every interval's curve on its side of each plane
      // (the basis points enclose the curve), every hull point on the other.
      const ClampedBSpline s(0.0, p.dt, res.q);
      for (size_t k = 0; k < p.pairs.size(); ++k) {
        const int j = p.pairs[k].interval;
        const Plane& pl = res.planes[k];
        for (int i = 0; i <= 200; ++i) {
          const Vec3 x = s.evalDeBoor((j + i / 200.0) * p.dt);
          EXPECT_LE(pl.n.dot(x) + pl.d, -1.0 + o.feasibility_tol) << "pair " << k;
        }
        const Points3& H = *p.pairs[k].hull;
        for (Eigen::Index c = 0; c < H.cols(); ++c) {
          EXPECT_GE(pl.n.dot(H.col(c)) + pl.d, 1.0 - o.feasibility_tol) << "pair " << k;
        }
      }
    }
  }
  RecordProperty("feasible", feasible);
  RecordProperty("runs", runs);
  EXPECT_GT(feasible, 0);
}

}  // namespace
}  // namespace mader::test
