// Outer polyhedral representations of other objects over a window: every densely sampled
// position (step 1e-4 s), inflated by the box, must lie inside the hull of the returned
// points. Checked with the brute-force hull oracle of test_util.hpp.
#include "mader/enclosure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "mader/bspline.hpp"
#include "test_util.hpp"

namespace mader::test {
namespace {

constexpr double kDenseStep = 1e-4;  // s

// Position from the definition: the segment's cubic, holding outside [t_0, t_m].
Vec3 truePosition(const PiecewisePolynomial& pp, double t, int deriv = 0) {
  if (t < pp.times.front()) {
    return deriv == 0 ? Vec3(pp.coeffs.front().col(3)) : Vec3(Vec3::Zero());
  }
  if (t > pp.times.back()) {
    return deriv == 0 ? cubicAt(pp.coeffs.back(), 1.0) : Vec3(Vec3::Zero());
  }
  int i = 0;
  while (i + 1 < pp.numSegments() && t >= pp.times[i + 1]) ++i;
  const double h = pp.times[i + 1] - pp.times[i];
  return cubicAt(pp.coeffs[i], (t - pp.times[i]) / h, deriv) / std::pow(h, deriv);
}

std::vector<double> denseTimes(double ta, double tb) {
  std::vector<double> ts;
  const int n = static_cast<int>(std::ceil((tb - ta) / kDenseStep));
  for (int k = 0; k <= n; ++k) ts.push_back(k == n ? tb : ta + k * kDenseStep);
  return ts;
}

// Largest excess, over dense times of [ta, tb] and the 8 corners of the inflated box, of the
// true positions outside hull(E). <= ~1e-9 means enclosed.
double worstExcess(const PiecewisePolynomial& pp, const Vec3& inflate, double ta, double tb,
                   const Points3& E, double* scale) {
  const HullOracle oracle(E);
  *scale = 1.0 + oracle.scale() + E.cwiseAbs().maxCoeff();
  std::vector<double> ts = denseTimes(ta, tb);
  for (double t : pp.times) {
    if (t > ta && t < tb) ts.push_back(t);
  }
  double worst = -1e300;
  for (double t : ts) {
    const Vec3 p = truePosition(pp, t);
    for (int c = 0; c < 8; ++c) {
      const Vec3 s((c & 1) ? 1.0 : -1.0, (c & 2) ? 1.0 : -1.0, (c & 4) ? 1.0 : -1.0);
      worst = std::max(worst, oracle.excess(p + s.cwiseProduct(inflate)));
    }
  }
  return worst;
}

void expectEncloses(const PiecewisePolynomial& pp, const Vec3& inflate, double ta, double tb,
                    const Points3& E, const std::string& what) {
  ASSERT_GT(E.cols(), 0) << what;
  ASSERT_TRUE(E.allFinite()) << what;
  double scale = 1.0;
  const double worst = worstExcess(pp, inflate, ta, tb, E, &scale);
  EXPECT_LE(worst, 1e-9 * scale) << what << ": window [" << ta << ", " << tb << "] of ["
                                 << pp.startTime() << ", " << pp.endTime() << "], " << E.cols()
                                 << " points";
}

// Random trajectories: C1 Hermite pieces with uneven breakpoints, the C2 wire form of a
// clamped B-spline, a straight line and a constant.
PiecewisePolynomial randomTrajectory(std::mt19937& rng, int kind) {
  switch (kind % 4) {
    case 0:
      return randomHermite(rng, 1 + static_cast<int>(rng() % 5), uniform(rng, -3, 3));
    case 1: {
      const int num_pol = 1 + static_cast<int>(rng() % 7);
      std::vector<Vec3> q(num_pol + 3);
      for (Vec3& p : q) p = randomVec3(rng, -4.0, 4.0);
      return ClampedBSpline(uniform(rng, -3, 3), uniform(rng, 0.1, 0.8), q).toPiecewise();
    }
    case 2: {
      PiecewisePolynomial pp;
      pp.times = {0.0, uniform(rng, 0.2, 2.0)};
      Mat34 c = Mat34::Zero();
      c.col(2) = randomVec3(rng, -3.0, 3.0);
      c.col(3) = randomVec3(rng, -3.0, 3.0);
      pp.coeffs = {c};
      return pp;
    }
    default: {
      PiecewisePolynomial pp;
      pp.times = {0.0, 1.0};
      Mat34 c = Mat34::Zero();
      c.col(3) = randomVec3(rng, -3.0, 3.0);
      pp.coeffs = {c};
      return pp;
    }
  }
}

// Windows of at most `max_len` seconds: inside, across breakpoints, partly or wholly before the
// start and after the end.
std::vector<std::pair<double, double>> randomWindows(std::mt19937& rng,
                                                     const PiecewisePolynomial& pp,
                                                     double max_len) {
  const double t0 = pp.startTime(), tm = pp.endTime();
  std::vector<std::pair<double, double>> w;
  auto add = [&](double a, double len) {
    w.emplace_back(a, a + std::max(1e-3, std::min(len, max_len)));
  };
  add(uniform(rng, t0, tm), uniform(rng, 0.01, max_len));
  add(uniform(rng, t0, tm), uniform(rng, 0.01, 0.1));
  add(t0 - uniform(rng, 0.0, 0.5 * max_len), uniform(rng, 0.01, max_len));
  add(tm - uniform(rng, 0.0, 0.5 * max_len), uniform(rng, 0.01, max_len));
  add(tm + uniform(rng, 0.0, 1.0), uniform(rng, 0.01, max_len));
  add(t0 - uniform(rng, 0.3, 1.0), 0.2);
  const int s = static_cast<int>(rng() % pp.numSegments());
  add(pp.times[s], std::min(max_len, pp.times[s + 1] - pp.times[s]));
  return w;
}

TEST(SampledEnclosure, ContainsTheInflatedTrajectory) {
  auto rng = makeRng(1);
  const int count = testCount(20);
  for (int it = 0; it < count; ++it) {
    const PiecewisePolynomial pp = randomTrajectory(rng, it);
    ASSERT_EQ(pp.validate(), "");
    for (const auto& [ta, tb] : randomWindows(rng, pp, 0.8)) {
      const double gamma = uniform(rng, 0.02, 0.3);
      const Vec3 inflate = rng() % 4 == 0 ? Vec3::Zero() : randomVec3(rng, 0.0, 0.5);
      const Points3 E = sampledEnclosure(pp, inflate, ta, tb, gamma);
      expectEncloses(pp, inflate, ta, tb, E,
                     "case " + std::to_string(it) + " gamma " + std::to_string(gamma));
      // Not much larger than needed: every returned point is within the inflation plus the
      // chord bound (max |p''| gamma^2 / 8) of some position in the window.
      Vec3 acc = Vec3::Zero(), vel = Vec3::Zero();
      const std::vector<double> ts = denseTimes(ta, tb);
      for (double t : ts) {
        acc = acc.cwiseMax(truePosition(pp, t, 2).cwiseAbs());
        vel = vel.cwiseMax(truePosition(pp, t, 1).cwiseAbs());
      }
      for (double t : pp.times) {  // one-sided values at the breakpoints
        if (t < ta || t > tb) continue;
        for (double e : {-1e-12, 1e-12}) acc = acc.cwiseMax(truePosition(pp, t + e, 2).cwiseAbs());
      }
      const Vec3 allowed =
          inflate + acc * (gamma * gamma / 8.0) * 1.01 + vel * kDenseStep + Vec3::Constant(1e-9);
      for (Eigen::Index k = 0; k < E.cols(); ++k) {
        double best = 1e300;
        for (double t : ts) {
          const Vec3 d = (E.col(k) - truePosition(pp, t)).cwiseAbs() - allowed;
          best = std::min(best, d.maxCoeff());
        }
        EXPECT_LE(best, 0.0) << "point " << k << " is far from the trajectory";
      }
    }
  }
}

// A window shorter than gamma and windows that are exact multiples of gamma.
TEST(SampledEnclosure, ShortAndExactWindows) {
  auto rng = makeRng(2);
  const PiecewisePolynomial pp = randomHermite(rng, 4, 0.0);
  const Vec3 inflate(0.1, 0.2, 0.3);
  for (auto [ta, tb, gamma] : {std::tuple<double, double, double>{0.05, 0.08, 0.1},
                               {0.0, 0.3, 0.1},
                               {0.1, 0.5, 0.1},
                               {0.2, 0.2 + 1e-6, 0.1},
                               {0.0, pp.endTime(), 0.25}}) {
    const Points3 E = sampledEnclosure(pp, inflate, ta, tb, gamma);
    expectEncloses(pp, inflate, ta, tb, E, "gamma " + std::to_string(gamma));
  }
}

TEST(MinvoEnclosure, ContainsTheInflatedTrajectory) {
  auto rng = makeRng(3);
  const int count = testCount(20);
  for (int it = 0; it < count; ++it) {
    const PiecewisePolynomial pp = randomTrajectory(rng, it);
    for (const auto& [ta, tb] : randomWindows(rng, pp, 0.8)) {
      const Vec3 inflate = rng() % 4 == 0 ? Vec3::Zero() : randomVec3(rng, 0.0, 0.5);
      const Points3 E = minvoEnclosure(pp, inflate, ta, tb);
      expectEncloses(pp, inflate, ta, tb, E, "case " + std::to_string(it));
    }
  }
}

// Wholly before the start or after the end: the held point, inflated, i.e. one box.
TEST(MinvoEnclosure, HoldWindowsGiveTheBoxAroundTheHeldPoint) {
  auto rng = makeRng(4);
  const PiecewisePolynomial pp = randomHermite(rng, 3, 1.0);
  const Vec3 inflate(0.3, 0.1, 0.2);
  const Vec3 p0 = pp.coeffs.front().col(3), pm = cubicAt(pp.coeffs.back(), 1.0);
  for (auto [ta, tb, p] : {std::tuple<double, double, Vec3>{-2.0, 0.5, p0},
                           {pp.endTime() + 0.1, pp.endTime() + 3.0, pm},
                           {pp.endTime(), pp.endTime() + 1.0, pm}}) {
    const Points3 E = minvoEnclosure(pp, inflate, ta, tb);
    ASSERT_EQ(E.cols(), 8);
    std::set<std::tuple<double, double, double>> got, want;
    for (int c = 0; c < 8; ++c) {
      const Vec3 s((c & 1) ? 1.0 : -1.0, (c & 2) ? 1.0 : -1.0, (c & 4) ? 1.0 : -1.0);
      const Vec3 w = p + s.cwiseProduct(inflate);
      want.emplace(std::round(w.x() * 1e9), std::round(w.y() * 1e9), std::round(w.z() * 1e9));
      got.emplace(std::round(E(0, c) * 1e9), std::round(E(1, c) * 1e9), std::round(E(2, c) * 1e9));
    }
    EXPECT_EQ(got, want);
  }
}

// Tightness: inside one piece and without inflation the enclosure is a tetrahedron no larger
// than the Bernstein one of the same piece (built from the end positions and velocities).
TEST(MinvoEnclosure, SinglePieceIsTighterThanBernstein) {
  auto rng = makeRng(5);
  const int count = testCount(30);
  int tighter = 0;
  for (int it = 0; it < count; ++it) {
    const PiecewisePolynomial pp = randomHermite(rng, 2, 0.0);
    const double ta = uniform(rng, pp.times[0], pp.times[1]);
    const double tb = uniform(rng, ta, pp.times[1]);
    if (tb - ta < 1e-2) continue;
    const Points3 E = minvoEnclosure(pp, Vec3::Zero(), ta, tb);
    expectEncloses(pp, Vec3::Zero(), ta, tb, E, "case " + std::to_string(it));
    ASSERT_EQ(E.cols(), 4);
    const double h = tb - ta;
    Mat34 B;
    B.col(0) = truePosition(pp, ta);
    B.col(1) = B.col(0) + h * truePosition(pp, ta, 1) / 3.0;
    B.col(3) = truePosition(pp, tb);
    B.col(2) = B.col(3) - h * truePosition(pp, tb, 1) / 3.0;
    auto vol = [](const Points3& P) {
      Mat3 M;
      for (int k = 0; k < 3; ++k) M.col(k) = P.col(k + 1) - P.col(0);
      return std::abs(M.determinant()) / 6.0;
    };
    const double vm = vol(E), vb = vol(B);
    if (vb < 1e-12) continue;
    EXPECT_LT(vm, vb) << "case " << it;
    tighter += vm < vb / 2.0;
  }
  EXPECT_GT(tighter, 0);
}

TEST(TrajectoryBounds, ContainDenseSamplesAndTheSampledSets) {
  auto rng = makeRng(41);
  const int count = testCount(60);
  for (int t = 0; t < count; ++t) {
    const PiecewisePolynomial pp = randomHermite(rng, 1 + t % 12, 3.0);
    // Windows inside, across either end and wholly outside the breakpoints (holds).
    const double ta = uniform(rng, 2.0, pp.endTime()), tb = ta + uniform(rng, 0.0, 3.0);
    Vec3 lo, hi, acc;
    trajectoryBounds(pp, ta, tb, &lo, &hi, &acc);
    double worst_p = 0.0, worst_a = 0.0;
    for (double s : denseTimes(ta, std::max(tb, ta + kDenseStep))) {
      if (s > tb) break;
      const Vec3 x = truePosition(pp, s);
      worst_p = std::max({worst_p, (lo - x).maxCoeff(), (x - hi).maxCoeff()});
      // One-sided at the breakpoints: both pieces' values.
      for (double e : {-1e-9, 0.0, 1e-9}) {
        if (s + e < ta || s + e > tb) continue;
        worst_a = std::max(worst_a, (truePosition(pp, s + e, 2).cwiseAbs() - acc).maxCoeff());
      }
    }
    EXPECT_LE(worst_p, 1e-9) << "trial " << t;
    EXPECT_LE(worst_a, 1e-6 * (1.0 + acc.maxCoeff())) << "trial " << t;
    // Every sampled set of the window lies in the box grown by the inflation and the chord
    // bound of its step (the planner drops obstacles on this).
    if (tb > ta) {
      const Vec3 inflate(0.3, 0.2, 0.5);
      const double gamma = 0.1;
      const Points3 E = sampledEnclosure(pp, inflate, ta, tb, gamma);
      const Vec3 grow = inflate + acc * (gamma * gamma / 8.0);
      for (Eigen::Index k = 0; k < E.cols(); ++k) {
        EXPECT_TRUE((E.col(k).array() >= (lo - grow).array() - 1e-9).all() &&
                    (E.col(k).array() <= (hi + grow).array() + 1e-9).all())
            << "trial " << t;
      }
    }
  }
}

TEST(TrajectoryBounds, AHeldPointGivesThePoint) {
  auto rng = makeRng(42);
  const PiecewisePolynomial pp = randomHermite(rng, 3, 0.0);
  Vec3 lo, hi, acc;
  trajectoryBounds(pp, pp.endTime() + 1.0, pp.endTime() + 2.0, &lo, &hi, &acc);
  const Vec3 end = truePosition(pp, pp.endTime());
  EXPECT_LT((lo - end).norm(), 1e-12);
  EXPECT_LT((hi - end).norm(), 1e-12);
  EXPECT_EQ(acc, Vec3::Zero());
}

TEST(BoxEnclosure, CornersOfTheInflatedBox) {
  auto rng = makeRng(6);
  for (int it = 0; it < 20; ++it) {
    Box box;
    box.center = randomVec3(rng, -10.0, 10.0);
    box.half_extent = randomVec3(rng, 0.0, 2.0);
    const Vec3 own = randomVec3(rng, 0.0, 0.5);
    const Points3 E = boxEnclosure(box, own);
    ASSERT_EQ(E.cols(), 8);
    const Vec3 h = box.half_extent + own;
    std::set<std::tuple<int, int, int>> signs;
    for (int c = 0; c < 8; ++c) {
      const Vec3 d = E.col(c) - box.center;
      EXPECT_LT((d.cwiseAbs() - h).cwiseAbs().maxCoeff(), 1e-12);
      signs.emplace(d.x() > 0, d.y() > 0, d.z() > 0);
    }
    EXPECT_EQ(signs.size(), 8u);
    const HullOracle oracle(E);
    for (int k = 0; k < 50; ++k) {
      const Vec3 inside = box.center + randomVec3(rng).cwiseProduct(h);
      EXPECT_TRUE(oracle.contains(inside));
    }
    const Vec3 outside = box.center + Vec3(h.x() + 1e-3, 0.0, 0.0);
    EXPECT_FALSE(oracle.contains(outside));
  }
}

}  // namespace
}  // namespace mader::test
