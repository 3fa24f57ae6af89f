// Quantiles (the project's one definition) against known values and a brute-force reading of the
// definition; the summary against its parts.
#include "mader/statistics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "test_util.hpp"

namespace mader::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The definition read literally: the k-th smallest finite value by selection (no sort), and
// linear interpolation between ranks floor(q (n - 1)) and the next.
double reference(const std::vector<double>& v, double q) {
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  const double pos = q * (f.size() - 1);
  const size_t lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, f.size() - 1);
  std::vector<double> a = f, b = f;
  std::nth_element(a.begin(), a.begin() + lo, a.end());
  std::nth_element(b.begin(), b.begin() + hi, b.end());
  return a[lo] + (pos - lo) * (b[hi] - a[lo]);
}

TEST(Quantile, KnownValues) {
  EXPECT_EQ(quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_EQ(quantile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);  // the mean of the middle two
  EXPECT_EQ(quantile({5.0}, 0.95), 5.0);
  EXPECT_EQ(quantile({1.0, 2.0, 3.0, 4.0, 5.0}, 0.0), 1.0);
  EXPECT_EQ(quantile({1.0, 2.0, 3.0, 4.0, 5.0}, 1.0), 5.0);
  EXPECT_EQ(quantile({1.0, 2.0, 3.0, 4.0, 5.0}, 0.25), 2.0);
  // 1..20: position 0.95 * 19 = 18.05, between 19 and 20, as NumPy's default.
  std::vector<double> v;
  for (int i = 1; i <= 20; ++i) v.push_back(i);
  EXPECT_NEAR(quantile(v, 0.95), 19.05, 1e-12);
  // 0, 10: q 0.3 is 3.
  EXPECT_NEAR(quantile({10.0, 0.0}, 0.3), 3.0, 1e-12);
}

TEST(Quantile, NonFiniteValuesAreLeftOutAndBadInputsAreNaN) {
  EXPECT_EQ(quantile({1.0, kNaN, 3.0}, 0.5), 2.0);
  EXPECT_EQ(quantile({kInf, 1.0, -kInf, 3.0}, 1.0), 3.0);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
  EXPECT_TRUE(std::isnan(quantile({kNaN, kInf}, 0.5)));
  EXPECT_TRUE(std::isnan(quantile({1.0, 2.0}, -0.1)));
  EXPECT_TRUE(std::isnan(quantile({1.0, 2.0}, 1.1)));
  EXPECT_TRUE(std::isnan(quantile({1.0, 2.0}, kNaN)));
}

TEST(Quantile, MatchesTheDefinitionOnRandomSamples) {
  auto rng = makeRng(1);
  for (int c = 0; c < testCount(300); ++c) {
    const int n = 1 + static_cast<int>(uniform(rng, 0.0, 200.0));
    std::vector<double> v;
    for (int i = 0; i < n; ++i) {
      const double r = uniform(rng, 0.0, 1.0);
      // Some ties, some non-finite values.
      v.push_back(r < 0.05  ? kNaN
                  : r < 0.1 ? std::floor(uniform(rng, 0.0, 3.0))
                            : std::exp(uniform(rng, -5.0, 5.0)));
    }
    const bool any_finite =
        std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    for (double q : {0.0, 0.05, 0.5, 0.95, 1.0, uniform(rng, 0.0, 1.0)}) {
      const double got = quantile(v, q);
      if (!any_finite) {
        EXPECT_TRUE(std::isnan(got));
        continue;
      }
      EXPECT_DOUBLE_EQ(got, reference(v, q));
      // Monotone in q.
      EXPECT_LE(quantile(v, 0.25 * q), got);
    }
  }
}

TEST(Summary, CarriesCountMeanQuantilesAndMax) {
  auto rng = makeRng(2);
  for (int c = 0; c < testCount(100); ++c) {
    const int n = static_cast<int>(uniform(rng, 0.0, 50.0));
    std::vector<double> v;
    double sum = 0.0, mx = -kInf;
    int finite = 0;
    for (int i = 0; i < n; ++i) {
      const double x = uniform(rng, 0.0, 1.0) < 0.1 ? kNaN : uniform(rng, -10.0, 10.0);
      v.push_back(x);
      if (std::isfinite(x)) {
        ++finite;
        sum += x;
        mx = std::max(mx, x);
      }
    }
    const Summary s = summarize(v);
    EXPECT_EQ(s.count, finite);
    if (finite == 0) {
      EXPECT_TRUE(std::isnan(s.mean) && std::isnan(s.median) && std::isnan(s.p95) &&
                  std::isnan(s.max));
      continue;
    }
    EXPECT_DOUBLE_EQ(s.mean, sum / finite);
    EXPECT_EQ(s.median, quantile(v, 0.5));
    EXPECT_EQ(s.p95, quantile(v, 0.95));
    EXPECT_EQ(s.max, mx);
  }
}

}  // namespace
}  // namespace mader::test
