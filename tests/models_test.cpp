// Obstacle motion models: formulas, analytic derivatives against finite differences, bounds,
// validation. Randomized cases take MADER_TEST_SEED and MADER_TEST_COUNT from the environment.
#include "mader_sim/models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

namespace mader::sim {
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

Vec3 randomVec(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return Vec3(u(rng), u(rng), u(rng));
}

Model randomTrefoil(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Trefoil tr;
  tr.scale = 0.2 + 2.8 * u(rng);
  tr.slower = (0.5 + 2.5 * u(rng)) * (u(rng) < 0.2 ? -1.0 : 1.0);
  tr.phi = -2.0 * kPi + 4.0 * kPi * u(rng);
  tr.offset = randomVec(rng, -10.0, 10.0);
  return Model{tr, randomVec(rng, 0.1, 1.0)};
}

Model randomUpDown(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  UpDown ud;
  ud.center = randomVec(rng, -10.0, 10.0);
  ud.amplitude = 3.0 * u(rng);
  ud.period = 0.5 + 7.5 * u(rng);
  ud.phase = -kPi + 2.0 * kPi * u(rng);
  return Model{ud, randomVec(rng, 0.1, 4.0)};
}

// A time scale of the motion, for finite-difference steps.
double timeScale(const Model& m) {
  if (const auto* tr = std::get_if<Trefoil>(&m.motion)) return std::abs(tr->slower);
  if (const auto* ud = std::get_if<UpDown>(&m.motion)) return ud->period / (2.0 * kPi);
  return 1.0;
}

// Fourth-order central difference of f at t with step h.
template <typename F>
Vec3 centralDiff(const F& f, double t, double h) {
  return (-f(t + 2 * h) + 8.0 * f(t + h) - 8.0 * f(t - h) + f(t - 2 * h)) / (12.0 * h);
}

void expectDerivativesMatch(const Model& m, double t) {
  const double h = 1e-3 * timeScale(m);
  const double scale = 1.0 + m.velocityBound().maxCoeff() + m.accelerationBound().maxCoeff();
  const double tol = 1e-8 * scale / std::min(1.0, timeScale(m) * timeScale(m));
  auto pos = [&](double s) { return m.position(s); };
  auto vel = [&](double s) { return m.velocity(s); };
  auto acc = [&](double s) { return m.acceleration(s); };
  EXPECT_LT((m.velocity(t) - centralDiff(pos, t, h)).cwiseAbs().maxCoeff(), tol) << "t=" << t;
  EXPECT_LT((m.acceleration(t) - centralDiff(vel, t, h)).cwiseAbs().maxCoeff(), tol) << "t=" << t;
  EXPECT_LT((m.jerk(t) - centralDiff(acc, t, h)).cwiseAbs().maxCoeff(), 10 * tol) << "t=" << t;
  // Second difference of position, independent of velocity().
  const Vec3 second = (m.position(t + h) - 2.0 * m.position(t) + m.position(t - h)) / (h * h);
  EXPECT_LT((m.acceleration(t) - second).cwiseAbs().maxCoeff(), 1e-4 * scale) << "t=" << t;
}

TEST(Trefoil, MatchesTheDesignFormula) {
  Trefoil tr;
  tr.scale = 1.3;
  tr.slower = 1.7;
  tr.phi = 0.4;
  tr.offset = Vec3(10.0, -2.0, 1.5);
  const Model m{tr, Vec3::Constant(0.4)};
  for (double t : {-3.0, 0.0, 0.25, 1.0, 7.5, 100.0}) {
    const double tau = t / 1.7 + 0.4;
    const Vec3 expected(1.3 * (std::sin(tau) + 2 * std::sin(2 * tau)) + 10.0,
                        1.3 * (std::cos(tau) - 2 * std::cos(2 * tau)) - 2.0,
                        -1.3 * std::sin(3 * tau) + 1.5);
    EXPECT_LT((m.position(t) - expected).cwiseAbs().maxCoeff(), 1e-12) << "t=" << t;
  }
  // tau = 0: (x0, y0 - s, z0), moving with velocity s w (5, 0, -3).
  tr.phi = 0.0;
  const Model m0{tr, Vec3::Constant(0.4)};
  EXPECT_LT((m0.position(0.0) - Vec3(10.0, -2.0 - 1.3, 1.5)).norm(), 1e-12);
  EXPECT_LT((m0.velocity(0.0) - 1.3 / 1.7 * Vec3(5.0, 0.0, -3.0)).norm(), 1e-12);
}

TEST(Trefoil, IsPeriodic) {
  std::mt19937 rng(testSeed());
  for (int i = 0; i < testCount(20); ++i) {
    const Model m = randomTrefoil(rng);
    const double period = 2.0 * kPi * std::abs(std::get<Trefoil>(m.motion).slower);
    for (double t : {0.0, 0.3, 2.1}) {
      EXPECT_LT((m.position(t + period) - m.position(t)).norm(), 1e-9);
      EXPECT_LT((m.velocity(t + period) - m.velocity(t)).norm(), 1e-9);
    }
  }
}

TEST(Models, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(testSeed());
  std::uniform_real_distribution<double> ut(-50.0, 50.0);
  const int count = testCount(200);
  for (int i = 0; i < count; ++i) {
    expectDerivativesMatch(randomTrefoil(rng), ut(rng));
    expectDerivativesMatch(randomUpDown(rng), ut(rng));
  }
  expectDerivativesMatch(Model::fromBox(Box{Vec3(1, 2, 3), Vec3(1, 1, 1)}), 0.7);
}

TEST(Models, BoundsHoldAndAreAttainedWhereExact) {
  std::mt19937 rng(testSeed());
  for (int i = 0; i < testCount(20); ++i) {
    for (const Model& m : {randomTrefoil(rng), randomUpDown(rng)}) {
      const bool trefoil = std::holds_alternative<Trefoil>(m.motion);
      const double period = trefoil ? 2.0 * kPi * std::abs(std::get<Trefoil>(m.motion).slower)
                                    : std::get<UpDown>(m.motion).period;
      Vec3 vmax = Vec3::Zero(), amax = Vec3::Zero();
      const int n = 20000;
      for (int j = 0; j <= n; ++j) {
        const double t = period * j / n;
        vmax = vmax.cwiseMax(m.velocity(t).cwiseAbs());
        amax = amax.cwiseMax(m.acceleration(t).cwiseAbs());
      }
      const Vec3 vb = m.velocityBound(), ab = m.accelerationBound();
      for (int k = 0; k < 3; ++k) {
        EXPECT_LE(vmax[k], vb[k] * (1 + 1e-12) + 1e-15);
        EXPECT_LE(amax[k], ab[k] * (1 + 1e-12) + 1e-15);
      }
      if (trefoil) {
        // Attained: |vx| = 5 s w and |vz| = 3 s w at tau = 0; |ay| = |az| = 9 s w^2.
        EXPECT_GT(vmax.x(), 0.999 * vb.x());
        EXPECT_GT(vmax.z(), 0.999 * vb.z());
        EXPECT_GT(amax.y(), 0.999 * ab.y());
        EXPECT_GT(amax.z(), 0.999 * ab.z());
      } else {
        EXPECT_EQ(vb.x(), 0.0);
        EXPECT_EQ(vb.y(), 0.0);
        EXPECT_GE(vmax.z(), 0.999 * vb.z());
        EXPECT_GE(amax.z(), 0.999 * ab.z());
      }
    }
  }
}

TEST(UpDown, MovesAlongZOnly) {
  UpDown ud;
  ud.center = Vec3(3.0, -1.0, 2.0);
  ud.amplitude = 0.75;
  ud.period = 4.0;
  ud.phase = 0.0;
  const Model m{ud, Vec3(0.2, 0.2, 2.0)};
  EXPECT_LT((m.position(0.0) - Vec3(3.0, -1.0, 2.0)).norm(), 1e-15);
  EXPECT_LT((m.position(1.0) - Vec3(3.0, -1.0, 2.75)).norm(), 1e-15);
  EXPECT_LT((m.position(3.0) - Vec3(3.0, -1.0, 1.25)).norm(), 1e-15);
  EXPECT_LT((m.velocity(0.0) - Vec3(0.0, 0.0, 0.75 * 2 * kPi / 4.0)).norm(), 1e-15);
  EXPECT_LT((m.acceleration(1.0) - Vec3(0.0, 0.0, -0.75 * std::pow(2 * kPi / 4.0, 2))).norm(),
            1e-14);
  for (double t : {0.1, 1.7, 5.3}) {
    EXPECT_EQ(m.position(t).x(), 3.0);
    EXPECT_EQ(m.position(t).y(), -1.0);
    EXPECT_LT(std::abs(m.position(t + 4.0).z() - m.position(t).z()), 1e-14);
  }
  EXPECT_EQ(m.boxAt(1.0).half_extent, Vec3(0.2, 0.2, 2.0));
}

TEST(Static, HoldsStill) {
  const Box b{Vec3(1.0, 2.0, 3.0), Vec3(0.2, 0.2, 2.0)};
  const Model m = Model::fromBox(b);
  EXPECT_TRUE(m.validate().empty());
  for (double t : {-10.0, 0.0, 42.0}) {
    EXPECT_EQ(m.position(t), b.center);
    EXPECT_EQ(m.velocity(t), Vec3::Zero());
    EXPECT_EQ(m.acceleration(t), Vec3::Zero());
  }
  EXPECT_EQ(m.velocityBound(), Vec3::Zero());
  EXPECT_EQ(m.boxAt(5.0).center, b.center);
  EXPECT_EQ(m.boxAt(5.0).half_extent, b.half_extent);
}

TEST(Models, ValidateAcceptsGoodAndRejectsBad) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Model{}.validate(), "");
  EXPECT_EQ((Model{Trefoil{}, Vec3::Constant(0.4)}).validate(), "");
  EXPECT_EQ((Model{UpDown{}, Vec3(0.2, 0.2, 2.0)}).validate(), "");
  Trefoil reversed;
  reversed.slower = -1.5;
  EXPECT_EQ((Model{reversed, Vec3::Constant(0.4)}).validate(), "");

  std::vector<Model> bad;
  auto trefoil = [](auto edit) {
    Trefoil tr;
    edit(tr);
    return Model{tr, Vec3::Constant(0.4)};
  };
  auto updown = [](auto edit) {
    UpDown ud;
    edit(ud);
    return Model{ud, Vec3::Constant(0.4)};
  };
  bad.push_back(trefoil([&](Trefoil& t) { t.scale = nan; }));
  bad.push_back(trefoil([&](Trefoil& t) { t.scale = 0.0; }));
  bad.push_back(trefoil([&](Trefoil& t) { t.scale = -1.0; }));
  bad.push_back(trefoil([&](Trefoil& t) { t.slower = 0.0; }));
  bad.push_back(trefoil([&](Trefoil& t) { t.slower = 1e-320; }));
  bad.push_back(trefoil([&](Trefoil& t) { t.slower = inf; }));
  bad.push_back(trefoil([&](Trefoil& t) { t.phi = nan; }));
  bad.push_back(trefoil([&](Trefoil& t) { t.offset.y() = inf; }));
  bad.push_back(updown([&](UpDown& u) { u.period = 0.0; }));
  bad.push_back(updown([&](UpDown& u) { u.period = -2.0; }));
  bad.push_back(updown([&](UpDown& u) { u.amplitude = -0.1; }));
  bad.push_back(updown([&](UpDown& u) { u.amplitude = nan; }));
  bad.push_back(updown([&](UpDown& u) { u.phase = inf; }));
  bad.push_back(updown([&](UpDown& u) { u.center.z() = nan; }));
  bad.push_back(Model{Static{Vec3(nan, 0, 0)}, Vec3::Constant(0.4)});
  bad.push_back(Model{Static{}, Vec3(0.4, 0.0, 0.4)});
  bad.push_back(Model{Static{}, Vec3(0.4, -0.1, 0.4)});
  bad.push_back(Model{Trefoil{}, Vec3(0.4, nan, 0.4)});
  for (size_t i = 0; i < bad.size(); ++i) EXPECT_NE(bad[i].validate(), "") << "case " << i;
}

}  // namespace
}  // namespace mader::sim
