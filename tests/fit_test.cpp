// Prediction fitting: Hermite reproduction of cubics, interpolation at the breakpoints, the
// error bound against 10x denser sampling and against the classical h^4 / 384 bound, fourth
// order convergence, and input validation. Randomized cases take MADER_TEST_SEED and
// MADER_TEST_COUNT from the environment.
#include "mader_obstacles/fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

namespace mader::obstacles {
namespace {

constexpr double kPi = 3.141592653589793238462643383280;

unsigned testSeed() {
  const char* s = std::getenv("MADER_TEST_SEED");
  return s ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : 20240611u;
}
int testCount(int fallback) {
  const char* s = std::getenv("MADER_TEST_COUNT");
  return s ? std::atoi(s) : fallback;
}

sim::Model randomTrefoil(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  sim::Trefoil tr;
  tr.scale = 0.2 + 2.8 * u(rng);
  tr.slower = 0.5 + 2.5 * u(rng);
  tr.phi = 2.0 * kPi * u(rng);
  tr.offset = Vec3(75.0 * u(rng), -3.0 + 6.0 * u(rng), 1.0 + u(rng));
  return sim::Model{tr, Vec3::Constant(0.4)};
}

sim::Model randomUpDown(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  sim::UpDown ud;
  ud.center = Vec3(75.0 * u(rng), -3.0 + 6.0 * u(rng), 1.5);
  ud.amplitude = 2.0 * u(rng);
  ud.period = 1.0 + 7.0 * u(rng);
  ud.phase = 2.0 * kPi * u(rng);
  return sim::Model{ud, Vec3(0.2, 0.2, 2.0)};
}

// Largest |model_k - trajectory_k| on samples 10x denser than the fit's, placed between the
// fit's own samples, with the trajectory evaluated through its public eval.
Vec3 denseError(const sim::Model& m, const PiecewisePolynomial& traj, int samples_per_segment) {
  Vec3 e = Vec3::Zero();
  const int sub = 10 * (samples_per_segment - 1);
  for (int i = 0; i < traj.numSegments(); ++i) {
    const double ta = traj.times[i], h = traj.times[i + 1] - ta;
    for (int j = 0; j < sub; ++j) {
      const double t = ta + h * (j + 0.5) / sub;
      e = e.cwiseMax((m.position(t) - traj.position(t)).cwiseAbs());
    }
  }
  return e;
}

struct Cubic {
  Eigen::Matrix<double, 3, 4> k;  // columns: t^3, t^2, t, 1
  Vec3 p(double t) const { return k * Eigen::Vector4d(t * t * t, t * t, t, 1.0); }
  Vec3 v(double t) const { return k * Eigen::Vector4d(3 * t * t, 2 * t, 1.0, 0.0); }
  Vec3 a(double t) const { return k * Eigen::Vector4d(6 * t, 2.0, 0.0, 0.0); }
};

TEST(Hermite, CoefficientsInterpolateEnds) {
  const Vec3 p0(1, 2, 3), v0(-1, 0.5, 2), p1(0, -1, 4), v1(3, 0, -2);
  const double h = 0.7;
  PiecewisePolynomial pp;
  pp.times = {2.0, 2.7};
  pp.coeffs = {hermiteCoeffs(p0, v0, p1, v1, h)};
  EXPECT_LT((pp.position(2.0) - p0).norm(), 1e-14);
  EXPECT_LT((pp.position(2.7) - p1).norm(), 1e-14);
  EXPECT_LT((pp.velocity(2.0) - v0).norm(), 1e-13);
  EXPECT_LT((pp.velocity(2.7) - v1).norm(), 1e-13);
}

TEST(Hermite, FitOfACubicReproducesIt) {
  std::mt19937 rng(testSeed());
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int c = 0; c < testCount(50); ++c) {
    Cubic q;
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 4; ++col) q.k(r, col) = u(rng);
    }
    const double t0 = u(rng), horizon = 3.0;
    MotionFunctions f;
    f.position = [&q](double t) { return q.p(t); };
    f.velocity = [&q](double t) { return q.v(t); };
    f.acceleration_bound = q.a(t0).cwiseAbs().cwiseMax(q.a(t0 + horizon).cwiseAbs());
    for (int segments : {1, 3, 7}) {
      const FitResult r = fitHermite(f, Vec3::Constant(0.1), t0, horizon, segments);
      ASSERT_TRUE(r.ok()) << r.error;
      EXPECT_LT(r.sampled_error.maxCoeff(), 1e-9);
      for (int j = 0; j <= 1000; ++j) {
        const double t = t0 + horizon * j / 1000.0;
        EXPECT_LT((r.trajectory.position(t) - q.p(t)).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_LT((r.trajectory.velocity(t) - q.v(t)).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_LT((r.trajectory.acceleration(t) - q.a(t)).cwiseAbs().maxCoeff(), 1e-8);
      }
    }
  }
}

TEST(Fit, InterpolatesTheModelAtBreakpoints) {
  std::mt19937 rng(testSeed());
  const sim::Model m = randomTrefoil(rng);
  const double t0 = 12.5, horizon = 4.0;
  const int segments = 40;
  const FitResult r = fitPrediction(m, t0, horizon, segments);
  ASSERT_TRUE(r.ok()) << r.error;
  const PiecewisePolynomial& tr = r.trajectory;
  EXPECT_EQ(tr.validate(), "");
  ASSERT_EQ(tr.numSegments(), segments);
  EXPECT_EQ(tr.startTime(), t0);
  EXPECT_EQ(tr.endTime(), t0 + horizon);
  for (int i = 0; i <= segments; ++i) {
    const double t = tr.times[i];
    EXPECT_NEAR(t, t0 + horizon * i / segments, 1e-12);
    EXPECT_LT((tr.position(t) - m.position(t)).norm(), 1e-12);
    EXPECT_LT((tr.velocity(t) - m.velocity(t)).norm(), 1e-11);
    if (i > 0 && i < segments) {
      // C1 across the breakpoint: the left segment at u = 1 agrees with the right one.
      const double h = tr.times[i] - tr.times[i - 1];
      const Mat34& cl = tr.coeffs[i - 1];
      const Vec3 pl = cl.rowwise().sum();
      const Vec3 vl = (3 * cl.col(0) + 2 * cl.col(1) + cl.col(2)) / h;
      EXPECT_LT((pl - tr.position(t)).norm(), 1e-12);
      EXPECT_LT((vl - tr.velocity(t)).norm(), 1e-11);
    }
  }
  EXPECT_EQ(r.inflated_half_extent, m.half_extent + r.max_error);
  EXPECT_TRUE((r.max_error.array() >= r.sampled_error.array()).all());
}

TEST(Fit, BoundDominatesTenTimesDenserSampling) {
  std::mt19937 rng(testSeed());
  for (int c = 0; c < testCount(10); ++c) {
    for (const sim::Model& m : {randomTrefoil(rng), randomUpDown(rng)}) {
      for (double horizon : {2.0, 4.0, 10.0}) {
        for (int segments : {2, 5, 40, 200}) {
          for (int samples : {kMinSamplesPerSegment, 80}) {
            const FitResult r = fitPrediction(m, 3.0, horizon, segments, samples);
            ASSERT_TRUE(r.ok()) << r.error;
            const Vec3 dense = denseError(m, r.trajectory, samples);
            for (int k = 0; k < 3; ++k) {
              EXPECT_LE(dense[k], r.max_error[k])
                  << "axis " << k << " horizon " << horizon << " segments " << segments;
              EXPECT_LE(r.sampled_error[k], r.max_error[k]);
              // Not loose either: at most twice the true error plus 10 micrometres.
              EXPECT_LE(r.max_error[k], 2.0 * dense[k] + 1e-5)
                  << "axis " << k << " horizon " << horizon << " segments " << segments;
            }
          }
        }
      }
    }
  }
}

TEST(Fit, ErrorWithinClassicalHermiteBound) {
  // |f - H| <= h^4 / 384 sup |f''''| for the cubic Hermite interpolant. For the trefoil,
  // sup |x''''|, |y''''| <= 33 s w^4 and sup |z''''| <= 81 s w^4.
  std::mt19937 rng(testSeed());
  for (int c = 0; c < testCount(10); ++c) {
    const sim::Model m = randomTrefoil(rng);
    const sim::Trefoil& tr = std::get<sim::Trefoil>(m.motion);
    const double w4 = std::pow(1.0 / tr.slower, 4);
    const Vec3 m4 = tr.scale * w4 * Vec3(33.0, 33.0, 81.0);
    for (int segments : {4, 16, 64}) {
      const double horizon = 6.0, h = horizon / segments;
      const FitResult r = fitPrediction(m, 0.0, horizon, segments);
      ASSERT_TRUE(r.ok()) << r.error;
      const Vec3 dense = denseError(m, r.trajectory, kMinSamplesPerSegment);
      const Vec3 classical = m4 * std::pow(h, 4) / 384.0;
      for (int k = 0; k < 3; ++k) EXPECT_LE(dense[k], classical[k] * (1 + 1e-9) + 1e-12);
    }
  }
}

TEST(Fit, ConvergesAtFourthOrder) {
  sim::Trefoil tr;
  tr.scale = 1.0;
  tr.slower = 1.1;
  const sim::Model m{tr, Vec3::Constant(0.4)};
  const FitResult coarse = fitPrediction(m, 0.0, 6.0, 8);
  const FitResult fine = fitPrediction(m, 0.0, 6.0, 16);
  ASSERT_TRUE(coarse.ok() && fine.ok());
  for (int k = 0; k < 3; ++k) {
    const double ratio = coarse.sampled_error[k] / fine.sampled_error[k];
    EXPECT_GT(ratio, 10.0) << "axis " << k;
    EXPECT_LT(ratio, 24.0) << "axis " << k;
  }
}

TEST(Fit, StaticObstacleIsExact) {
  const sim::Model m = sim::Model::fromBox(Box{Vec3(5.0, 1.0, 2.0), Vec3(0.2, 0.2, 2.0)});
  const FitResult r = fitPrediction(m, 1.0, 3.0, 4);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.sampled_error, Vec3::Zero());
  EXPECT_EQ(r.max_error, Vec3::Constant(kEvalSlack));
  EXPECT_EQ(r.inflated_half_extent, Vec3(0.2, 0.2, 2.0) + Vec3::Constant(kEvalSlack));
  EXPECT_EQ(r.trajectory.position(2.3), Vec3(5.0, 1.0, 2.0));
}

TEST(Fit, RejectsBadInputs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const sim::Model good{sim::Trefoil{}, Vec3::Constant(0.4)};
  auto rejected = [](const FitResult& r) {
    return !r.ok() && r.trajectory.coeffs.empty() && r.trajectory.times.empty();
  };
  EXPECT_TRUE(fitPrediction(good, 0.0, 4.0, 1).ok());
  EXPECT_TRUE(fitPrediction(good, 0.0, 4.0, kMaxSegments).ok());
  EXPECT_TRUE(rejected(fitPrediction(good, 0.0, 4.0, 0)));
  EXPECT_TRUE(rejected(fitPrediction(good, 0.0, 4.0, -3)));
  EXPECT_TRUE(rejected(fitPrediction(good, 0.0, 4.0, kMaxSegments + 1)));
  EXPECT_TRUE(rejected(fitPrediction(good, 0.0, 0.0, 10)));
  EXPECT_TRUE(rejected(fitPrediction(good, 0.0, -1.0, 10)));
  EXPECT_TRUE(rejected(fitPrediction(good, 0.0, nan, 10)));
  EXPECT_TRUE(rejected(fitPrediction(good, 0.0, inf, 10)));
  EXPECT_TRUE(rejected(fitPrediction(good, nan, 4.0, 10)));
  EXPECT_TRUE(rejected(fitPrediction(good, -inf, 4.0, 10)));
  EXPECT_TRUE(rejected(fitPrediction(good, 1.5e308, 1e308, 10)));  // end time overflows
  EXPECT_TRUE(rejected(fitPrediction(good, 1e9, 1e-9, 100)));      // breakpoints collapse
  EXPECT_TRUE(rejected(fitPrediction(good, 0.0, 4.0, 10, kMinSamplesPerSegment - 1)));
  EXPECT_TRUE(rejected(fitPrediction(good, 0.0, 4.0, 10, kMaxSamplesPerSegment + 1)));
  sim::Trefoil zero_slower;
  zero_slower.slower = 0.0;
  EXPECT_TRUE(rejected(fitPrediction(sim::Model{zero_slower, Vec3::Constant(0.4)}, 0.0, 4.0, 10)));
  EXPECT_TRUE(
      rejected(fitPrediction(sim::Model{sim::Trefoil{}, Vec3(0.4, 0.0, 0.4)}, 0.0, 4.0, 10)));

  MotionFunctions f;
  f.position = [](double) { return Vec3::Zero(); };
  EXPECT_TRUE(rejected(fitHermite(f, Vec3::Zero(), 0.0, 1.0, 4)));  // no velocity
  f.velocity = [](double) { return Vec3::Zero(); };
  EXPECT_TRUE(fitHermite(f, Vec3::Zero(), 0.0, 1.0, 4).ok());
  EXPECT_TRUE(rejected(fitHermite(f, Vec3(0.1, -0.1, 0.1), 0.0, 1.0, 4)));
  MotionFunctions bad_bound = f;
  bad_bound.acceleration_bound = Vec3(0.0, nan, 0.0);
  EXPECT_TRUE(rejected(fitHermite(bad_bound, Vec3::Zero(), 0.0, 1.0, 4)));
  bad_bound.acceleration_bound = Vec3(0.0, -1.0, 0.0);
  EXPECT_TRUE(rejected(fitHermite(bad_bound, Vec3::Zero(), 0.0, 1.0, 4)));
  MotionFunctions nan_inside = f;
  nan_inside.position = [nan](double t) {
    return t > 0.5 && t < 0.52 ? Vec3::Constant(nan) : Vec3::Zero();
  };
  EXPECT_TRUE(rejected(fitHermite(nan_inside, Vec3::Zero(), 0.0, 1.0, 4)));
}

}  // namespace
}  // namespace mader::obstacles
