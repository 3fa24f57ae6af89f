// The samples in core types (mader/samples.hpp): the flat coefficient layout of the wire, the
// content checks on it, the timing check and the reject counters. The DDS decoding that uses
// them is wire_test's.
#include "mader/samples.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace mader {
namespace {

// Two pieces over [0, 1, 3]; piece i, axis k: a u^3 + b u^2 + c u + d with (a, b, c, d) =
// 100 i + 10 k + (1, 2, 3, 4).
PiecewisePolynomial twoPieces() {
  PiecewisePolynomial p;
  p.times = {0.0, 1.0, 3.0};
  for (int i = 0; i < 2; ++i) {
    Mat34 m;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 4; ++c) m(k, c) = 100 * i + 10 * k + c + 1;
    p.coeffs.push_back(m);
  }
  return p;
}

TEST(Samples, FlatCoefficientsAreTwelvePerPieceFourPerAxis) {
  const std::vector<double> f = flatCoeffs(twoPieces());
  ASSERT_EQ(f.size(), 24u);
  EXPECT_EQ(f[0], 1.0);    // piece 0, x, a
  EXPECT_EQ(f[3], 4.0);    // piece 0, x, d
  EXPECT_EQ(f[4], 11.0);   // piece 0, y, a
  EXPECT_EQ(f[11], 24.0);  // piece 0, z, d
  EXPECT_EQ(f[12], 101.0); // piece 1, x, a
  EXPECT_EQ(f[23], 124.0); // piece 1, z, d
  PiecewisePolynomial back;
  const std::vector<double> t = {0.0, 1.0, 3.0};
  setFromFlat(t.data(), 3, f.data(), &back);
  EXPECT_EQ(back.times, t);
  ASSERT_EQ(back.coeffs.size(), 2u);
  EXPECT_EQ(back.coeffs[1], twoPieces().coeffs[1]);
}

TEST(Samples, CheckTrajectoryTakesTheFirstFailingCheck) {
  const std::vector<double> t = {0.0, 1.0, 3.0};
  const std::vector<double> c = flatCoeffs(twoPieces());
  const double h[3] = {0.1, 0.2, 0.3};
  auto check = [&](int id, uint64_t seq, double stamp, const double* he, std::vector<double> times,
                   std::vector<double> coeffs) {
    return checkTrajectory(id, seq, stamp, he, times.empty() ? nullptr : times.data(),
                           static_cast<uint32_t>(times.size()),
                           coeffs.empty() ? nullptr : coeffs.data(),
                           static_cast<uint32_t>(coeffs.size()));
  };
  EXPECT_EQ(check(7, 1, 0.5, h, t, c), Reject::kNone);
  EXPECT_EQ(check(kMaxId, 1, 0.5, h, t, c), Reject::kBadId);
  EXPECT_EQ(check(-1, 1, NAN, h, t, c), Reject::kBadId);  // the id before the numbers
  EXPECT_EQ(check(7, 1, NAN, h, t, c), Reject::kNonFinite);
  const double bad_h[3] = {0.1, -0.2, 0.3};
  EXPECT_EQ(check(7, 1, 0.5, bad_h, t, c), Reject::kBadHalfExtent);
  EXPECT_EQ(check(7, kMaxSeq + 1, 0.5, h, t, c), Reject::kTooLarge);
  EXPECT_EQ(check(7, 1, 0.5, h, {}, {}), Reject::kBadSizes);
  EXPECT_EQ(check(7, 1, 0.5, h, t, std::vector<double>(c.begin(), c.end() - 1)), Reject::kBadSizes);
  EXPECT_EQ(check(7, 1, 0.5, h, {0.0, 2.0, 1.0}, c), Reject::kBadTimes);
  std::vector<double> big = c;
  big[5] = 2e6;
  EXPECT_EQ(check(7, 1, 0.5, h, t, big), Reject::kTooLarge);
}

TEST(Samples, CheckTimingLimitsTheStampLeadAndAnAgentsStartSkew) {
  TrajectorySample m;
  m.traj = twoPieces();
  m.stamp = 0.5;
  EXPECT_EQ(checkTiming(m, 0.0), Reject::kNone);
  m.stamp = 5.5;  // more than kMaxStampLead ahead of now = 0
  EXPECT_EQ(checkTiming(m, 0.0), Reject::kOutOfTime);
  m.stamp = 1.5;  // starts 1.5 s before its stamp: too far for an agent, fine for an obstacle
  EXPECT_EQ(checkTiming(m, 2.0), Reject::kOutOfTime);
  m.kind = TrajectoryKind::kDynamicObstacle;
  EXPECT_EQ(checkTiming(m, 2.0), Reject::kNone);
}

TEST(Samples, RejectCountersSumAndNameTheReasons) {
  RejectCounters r;
  EXPECT_EQ(r.summary(), "");
  r.add(Reject::kForged);
  r.add(Reject::kNonFinite);
  r.add(Reject::kForged);
  EXPECT_EQ(r.total(), 3u);
  EXPECT_EQ(r.summary(), "non_finite=1 forged=2");
}

}  // namespace
}  // namespace mader
