// The pure fault-injection core (broker-free/fault_shim.hpp): delays, jitter, loss,
// duplication and reordering have the rates and bounds their spec says, schedules are
// reproducible from the seed, bad specs are rejected naming the item, and the delay queue
// releases in time order, first in first out among equal times.
//
// Statistical checks use 5-sigma tolerances derived from the sample size (binomial for rates,
// the central limit theorem for means), so that a failure means a bug, not bad luck.
// MADER_TEST_SEED and MADER_TEST_COUNT (messages per statistical test, at least 2000) change
// them.
#include "mader_sim/fault_shim.hpp"
#include "mader_sim/id_list.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "test_util.hpp"

namespace mader::sim {
namespace {

constexpr double kSigmas = 5.0;

// Messages per statistical test: MADER_TEST_COUNT, at least 2000 so that every check keeps its
// power.
int messageCount() { return std::max(2000, test::testCount(20000)); }

uint64_t seedFor(uint64_t salt) { return deriveSeed(test::testSeed(), salt); }

// Tolerance on an observed rate k / n of an event of probability p.
double binomialTolerance(double p, int n) {
  return kSigmas * std::sqrt(p * (1.0 - p) / n) + 1.0 / n;
}

FaultSpec parsed(const std::string& text) {
  FaultSpec s;
  const std::string err = parseFaultSpec(text, &s);
  EXPECT_EQ(err, "") << text;
  return s;
}

struct Stats {
  double mean = 0.0, var = 0.0;
};

Stats stats(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= x.size();
  for (double v : x) s.var += (v - s.mean) * (v - s.mean);
  s.var /= (x.size() - 1);
  return s;
}

// Hand-over times: a message every `period` from t0.
double handTime(int k, double period = 0.01, double t0 = 1000.0) { return t0 + period * k; }

// Delays of the single copy of every message (the spec must have no loss or duplication).
std::vector<double> singleDelays(const FaultSpec& spec, uint64_t seed, int n) {
  FaultShim shim(spec, seed);
  std::vector<double> d;
  for (int k = 0; k < n; ++k) {
    const double now = handTime(k);
    const std::vector<double> r = shim.schedule(now);
    EXPECT_EQ(r.size(), 1u);
    if (r.size() == 1) d.push_back(r[0] - now);
  }
  return d;
}

TEST(FaultShim, NoFaultsReleasesAtOnce) {
  FaultShim shim(FaultSpec(), seedFor(1));
  EXPECT_TRUE(shim.spec().none());
  auto rng = test::makeRng(1);
  for (int k = 0; k < 1000; ++k) {
    const double now = test::uniform(rng, 0.0, 1e5);
    EXPECT_EQ(shim.schedule(now), std::vector<double>{now});
  }
  EXPECT_EQ(shim.counters().handed, 1000u);
  EXPECT_EQ(shim.counters().delivered, 1000u);
  EXPECT_EQ(shim.counters().delay_max_s, 0.0);
}

TEST(FaultShim, FixedDelayIsExact) {
  FaultSpec spec;
  spec.delay_s = 0.1;
  FaultShim shim(spec, seedFor(2));
  EXPECT_EQ(shim.error(), "");
  auto rng = test::makeRng(2);
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    const double now = test::uniform(rng, 0.0, 1e5);
    EXPECT_EQ(shim.schedule(now), std::vector<double>{now + 0.1});
  }
  const FaultCounters& c = shim.counters();
  EXPECT_EQ(c.handed, static_cast<uint64_t>(n));
  EXPECT_EQ(c.delivered, static_cast<uint64_t>(n));
  EXPECT_EQ(c.dropped + c.duplicated + c.reordered, 0u);
  EXPECT_EQ(c.delay_max_s, 0.1);
  EXPECT_NEAR(c.meanDelay(), 0.1, 1e-12);
}

TEST(FaultShim, UniformJitterWithinBoundsWithTheRightMean) {
  const double delay = 0.1, w = 0.02;
  const FaultSpec spec = parsed("delay=100ms,jitter=uniform:20ms");
  const int n = messageCount();
  FaultShim shim(spec, seedFor(3));
  std::vector<double> extra;
  for (int k = 0; k < n; ++k) {
    const double now = handTime(k);
    const std::vector<double> r = shim.schedule(now);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_GE(r[0], now + delay);
    EXPECT_LE(r[0], now + (delay + w));
    extra.push_back(r[0] - now - delay);
  }
  // Uniform on [0, w): mean w/2, standard deviation w/sqrt(12).
  const Stats s = stats(extra);
  EXPECT_NEAR(s.mean, w / 2, kSigmas * w / std::sqrt(12.0 * n) + 1e-12);
  EXPECT_NEAR(shim.counters().meanDelay(), delay + w / 2,
              kSigmas * w / std::sqrt(12.0 * n) + 1e-12);
  EXPECT_LE(shim.counters().delay_max_s, delay + w);
  // The variance w^2/12, within 5 sigma of its estimator (fourth moment of the uniform: w^4/80).
  const double var_sd = std::sqrt((w * w * w * w / 80 - w * w * w * w / 144) / n);
  EXPECT_NEAR(s.var, w * w / 12, kSigmas * var_sd);
}

TEST(FaultShim, NormalJitterHasItsMeanAndSpread) {
  const double delay = 1.0, sigma = 0.05;
  const FaultSpec spec = parsed("delay=1s,jitter=normal:50ms");
  const int n = messageCount();
  const std::vector<double> d = singleDelays(spec, seedFor(4), n);
  const Stats s = stats(d);
  // Truncation at 0 is 20 sigma away: the draw is normal(delay, sigma).
  EXPECT_NEAR(s.mean, delay, kSigmas * sigma / std::sqrt(n));
  EXPECT_NEAR(s.var, sigma * sigma, kSigmas * sigma * sigma * std::sqrt(2.0 / (n - 1)));
  // Tails: P(|x - delay| > sigma) = 0.3173.
  const double p = 0.31731050786291410;
  const double k =
      std::count_if(d.begin(), d.end(), [&](double x) { return std::abs(x - delay) > sigma; });
  EXPECT_NEAR(k / n, p, binomialTolerance(p, n));
}

TEST(FaultShim, NormalJitterIsTruncatedAtZeroTotalDelay) {
  // delay = sigma / 2: the draw is below 0 with probability Phi(-0.5) = 0.3085, and then the
  // total delay is exactly 0; never negative.
  const FaultSpec spec = parsed("delay=10ms,jitter=normal:20ms");
  const int n = messageCount();
  const std::vector<double> d = singleDelays(spec, seedFor(5), n);
  EXPECT_GE(*std::min_element(d.begin(), d.end()), 0.0);
  const double zeros = std::count(d.begin(), d.end(), 0.0);
  const double p = 0.30853753872598688;
  EXPECT_NEAR(zeros / n, p, binomialTolerance(p, n));
}

TEST(FaultShim, ExponentialJitterHasItsMean) {
  const double delay = 0.05, m = 0.03;
  const FaultSpec spec = parsed("delay=50ms,jitter=exponential:30ms");
  const int n = messageCount();
  const std::vector<double> d = singleDelays(spec, seedFor(6), n);
  EXPECT_GE(*std::min_element(d.begin(), d.end()), delay - 1e-12);
  // Mean m and standard deviation m.
  EXPECT_NEAR(stats(d).mean, delay + m, kSigmas * m / std::sqrt(n));
  // P(extra > m) = 1/e.
  const double p = std::exp(-1.0);
  const double k = std::count_if(d.begin(), d.end(), [&](double x) { return x - delay > m; });
  EXPECT_NEAR(k / n, p, binomialTolerance(p, n));
}

TEST(FaultShim, LossRateMatchesItsProbability) {
  for (double loss : {0.0, 0.1, 0.5, 1.0}) {
    FaultSpec spec;
    spec.delay_s = 0.02;
    spec.loss = loss;
    FaultShim shim(spec, seedFor(7));
    const int n = messageCount();
    int lost = 0;
    for (int k = 0; k < n; ++k) {
      const std::vector<double> r = shim.schedule(handTime(k));
      ASSERT_LE(r.size(), 1u);
      lost += r.empty();
    }
    EXPECT_NEAR(static_cast<double>(lost) / n, loss, binomialTolerance(loss, n)) << loss;
    if (loss == 0.0) {
      EXPECT_EQ(lost, 0);
    }
    if (loss == 1.0) {
      EXPECT_EQ(lost, n);
    }
    const FaultCounters& c = shim.counters();
    EXPECT_EQ(c.handed, static_cast<uint64_t>(n));
    EXPECT_EQ(c.dropped, static_cast<uint64_t>(lost));
    EXPECT_EQ(c.delivered, static_cast<uint64_t>(n - lost));
  }
}

TEST(FaultShim, DuplicationRateAndIndependentCopies) {
  for (double dup : {0.05, 0.5}) {
    const double w = 0.04;
    FaultSpec spec;
    spec.delay_s = 0.1;
    spec.jitter = Jitter{JitterKind::kUniform, w};
    spec.loss = 0.1;
    spec.dup = dup;
    FaultShim shim(spec, seedFor(8));
    const int n = messageCount();
    int lost = 0, twice = 0;
    std::vector<double> gaps;
    for (int k = 0; k < n; ++k) {
      const double now = handTime(k);
      const std::vector<double> r = shim.schedule(now);
      ASSERT_LE(r.size(), 2u);
      lost += r.empty();
      for (double t : r) {
        EXPECT_GE(t, now + 0.1);
        EXPECT_LE(t, now + (0.1 + w));
      }
      if (r.size() == 2) {
        ++twice;
        EXPECT_LE(r[0], r[1]);
        gaps.push_back(r[1] - r[0]);
      }
    }
    // Duplication applies to the messages that are not lost.
    const int kept = n - lost;
    EXPECT_NEAR(static_cast<double>(twice) / kept, dup, binomialTolerance(dup, kept)) << dup;
    const FaultCounters& c = shim.counters();
    EXPECT_EQ(c.duplicated, static_cast<uint64_t>(twice));
    EXPECT_EQ(c.delivered, static_cast<uint64_t>(kept + twice));
    // Independent uniform delays X, Y on [0, w): E|X - Y| = w/3, Var|X - Y| = w^2/18. A copy
    // that shared the original's delay would give gaps of 0.
    ASSERT_GT(gaps.size(), 30u);
    EXPECT_NEAR(stats(gaps).mean, w / 3, kSigmas * w / std::sqrt(18.0 * gaps.size())) << dup;
  }
}

TEST(FaultShim, ReorderLetsLaterMessagesOvertake) {
  // A message every 10 ms, fixed delay 100 ms, 20% held back by 30 ms: a held message is
  // released after the next two messages that are not held.
  const FaultSpec spec = parsed("delay=100ms,reorder=0.2:30ms");
  EXPECT_EQ(spec.reorder_s, 0.03);
  FaultShim shim(spec, seedFor(9));
  const int n = messageCount();
  std::vector<double> release;
  int held = 0;
  for (int k = 0; k < n; ++k) {
    const double now = handTime(k);
    const std::vector<double> r = shim.schedule(now);
    ASSERT_EQ(r.size(), 1u);
    // Exactly the delay, or the delay and the hold-back.
    const bool is_held = r[0] != now + 0.1;
    if (is_held) {
      EXPECT_EQ(r[0], now + (0.1 + 0.03));
    }
    held += is_held;
    release.push_back(r[0]);
  }
  EXPECT_EQ(shim.counters().reordered, static_cast<uint64_t>(held));
  EXPECT_NEAR(static_cast<double>(held) / n, 0.2, binomialTolerance(0.2, n));
  // Messages whose release comes before that of a message handed over earlier.
  int overtaking = 0;
  double latest = -1.0;
  for (double t : release) {
    overtaking += t < latest;
    latest = std::max(latest, t);
  }
  EXPECT_GT(overtaking, 0);
  // Without reordering, a fixed delay keeps the hand-over order.
  FaultShim plain(parsed("delay=100ms"), seedFor(9));
  double last = -1.0;
  for (int k = 0; k < n; ++k) {
    const double t = plain.schedule(handTime(k))[0];
    EXPECT_GE(t, last);
    last = t;
  }
}

TEST(FaultShim, SameSeedSameScheduleOtherSeedOther) {
  const FaultSpec spec =
      parsed("delay=80ms,jitter=exponential:20ms,loss=0.2,dup=0.1,reorder=0.1:30ms");
  FaultShim a(spec, seedFor(10)), b(spec, seedFor(10)), c(spec, seedFor(11));
  int differences = 0;
  for (int k = 0; k < 500; ++k) {
    const double now = handTime(k);
    const std::vector<double> ra = a.schedule(now), rb = b.schedule(now), rc = c.schedule(now);
    EXPECT_EQ(ra, rb);
    differences += ra != rc;
  }
  EXPECT_EQ(a.summary(), b.summary());
  EXPECT_GT(differences, 400);
}

TEST(FaultShim, ChangingLossKeepsTheDrawsOfOtherMessages) {
  // Every message consumes the same draws, so with the same seed the messages that both
  // deliver are delivered at the same times.
  const FaultSpec base = parsed("delay=50ms,jitter=normal:10ms,dup=0.2,reorder=0.1");
  FaultSpec lossy = base;
  lossy.loss = 0.3;
  FaultShim a(base, seedFor(12)), b(lossy, seedFor(12));
  int compared = 0;
  for (int k = 0; k < 2000; ++k) {
    const double now = handTime(k);
    const std::vector<double> ra = a.schedule(now), rb = b.schedule(now);
    if (!rb.empty()) {
      EXPECT_EQ(ra, rb);
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
}

TEST(FaultShim, DerivedSeedsDiffer) {
  std::vector<uint64_t> seeds;
  for (uint64_t agent = 0; agent < 20; ++agent) {
    for (uint64_t stream = 0; stream < 4; ++stream) seeds.push_back(deriveSeed(7, agent, stream));
  }
  seeds.push_back(deriveSeed(8, 0, 0));
  std::sort(seeds.begin(), seeds.end());
  EXPECT_EQ(std::adjacent_find(seeds.begin(), seeds.end()), seeds.end());
  EXPECT_EQ(deriveSeed(7, 3, 1), deriveSeed(7, 3, 1));
}

TEST(FaultShim, InvalidSpecIsReportedAndMadeSafe) {
  FaultSpec spec;
  spec.delay_s = -1.0;
  spec.loss = std::nan("");
  spec.dup = 2.0;
  FaultShim shim(spec, seedFor(13));
  EXPECT_NE(shim.error(), "");
  EXPECT_EQ(shim.spec().validate(), "");
  EXPECT_EQ(shim.spec().delay_s, 0.0);
  EXPECT_EQ(shim.spec().loss, 0.0);
  EXPECT_EQ(shim.spec().dup, 1.0);
  const std::vector<double> r = shim.schedule(5.0);
  EXPECT_EQ(r, (std::vector<double>{5.0, 5.0}));
}

TEST(FaultSpecParse, ReadsEveryKey) {
  const FaultSpec s = parsed("delay=100ms,jitter=uniform:20ms,loss=0.1,dup=0.05,reorder=0.1:30ms");
  EXPECT_EQ(s.delay_s, 0.1);
  EXPECT_EQ(s.jitter.kind, JitterKind::kUniform);
  EXPECT_EQ(s.jitter.param_s, 0.02);
  EXPECT_EQ(s.loss, 0.1);
  EXPECT_EQ(s.dup, 0.05);
  EXPECT_EQ(s.reorder, 0.1);
  EXPECT_EQ(s.reorder_s, 0.03);

  const FaultSpec t = parsed(" delay = 0.25s , jitter=normal:1e-3s, reorder=0.5 ");
  EXPECT_EQ(t.delay_s, 0.25);
  EXPECT_EQ(t.jitter.kind, JitterKind::kNormal);
  EXPECT_EQ(t.jitter.param_s, 1e-3);
  EXPECT_EQ(t.reorder, 0.5);
  EXPECT_EQ(t.reorder_s, FaultSpec().reorder_s);
  EXPECT_EQ(parsed("jitter=exponential:5ms").jitter.kind, JitterKind::kExponential);
  EXPECT_EQ(parsed("jitter=none").jitter.kind, JitterKind::kNone);
  EXPECT_EQ(parsed("delay=0").delay_s, 0.0);
  EXPECT_EQ(parsed("loss=1,dup=0").loss, 1.0);
}

TEST(FaultSpecParse, EmptyMeansNoFaults) {
  FaultSpec s;
  s.loss = 0.5;  // overwritten by the defaults
  EXPECT_EQ(parseFaultSpec("", &s), "");
  EXPECT_TRUE(s.none());
  EXPECT_EQ(s.loss, 0.0);
  EXPECT_EQ(parseFaultSpec("   ", &s), "");
  EXPECT_TRUE(s.none());
  EXPECT_EQ(formatFaultSpec(FaultSpec()), "");
}

TEST(FaultSpecParse, FormatReadsBack) {
  auto rng = test::makeRng(14);
  const JitterKind kinds[] = {JitterKind::kNone, JitterKind::kUniform, JitterKind::kNormal,
                              JitterKind::kExponential};
  for (int i = 0; i < test::testCount(200); ++i) {
    FaultSpec s;
    // Round values (as written by people) and arbitrary ones.
    const bool round = i % 2 == 0;
    auto delay = [&] {
      const double x = test::uniform(rng, 0.0, 2.0);
      return round ? std::round(x * 1000.0) / 1000.0 : x;
    };
    auto prob = [&] {
      const double x = test::uniform(rng, 0.0, 1.0);
      return round ? std::round(x * 100.0) / 100.0 : x;
    };
    s.delay_s = delay();
    s.jitter.kind = kinds[i % 4];
    if (s.jitter.kind != JitterKind::kNone) s.jitter.param_s = delay();
    s.loss = prob();
    s.dup = prob();
    s.reorder = prob();
    s.reorder_s = delay();
    const std::string text = formatFaultSpec(s);
    FaultSpec back;
    ASSERT_EQ(parseFaultSpec(text, &back), "") << text;
    EXPECT_EQ(back.delay_s, s.delay_s) << text;
    EXPECT_EQ(back.jitter.kind, s.jitter.kind) << text;
    EXPECT_EQ(back.jitter.param_s, s.jitter.param_s) << text;
    EXPECT_EQ(back.loss, s.loss) << text;
    EXPECT_EQ(back.dup, s.dup) << text;
    EXPECT_EQ(back.reorder, s.reorder) << text;
    EXPECT_EQ(back.reorder_s, s.reorder_s) << text;
  }
  FaultSpec s;
  s.delay_s = 0.1;
  s.jitter = Jitter{JitterKind::kUniform, 0.02};
  s.loss = 0.1;
  EXPECT_EQ(formatFaultSpec(s), "delay=100ms,jitter=uniform:20ms,loss=0.1");
}

// The error for `text`, which must name `what`, and *out must be left as it was.
void expectError(const std::string& text, const std::string& what) {
  FaultSpec s;
  s.delay_s = 0.5;
  const std::string err = parseFaultSpec(text, &s);
  EXPECT_NE(err, "") << text;
  EXPECT_NE(err.find(what), std::string::npos) << "'" << text << "' gave: " << err;
  EXPECT_EQ(s.delay_s, 0.5) << text;
  EXPECT_EQ(s.loss, 0.0) << text;
}

TEST(FaultSpecParse, RejectsBadItemsNamingThem) {
  expectError("delay=100us", "delay=100us");  // bad unit
  expectError("delay=100us", "unit");
  expectError("delay=100", "needs a unit");
  expectError("delay=-5ms", "delay=-5ms");  // negative
  expectError("delay=61s", ">= 0 and <= 60");
  expectError("loss=0.1,delay=-5ms", "delay=-5ms");
  expectError("loss=1.5", "loss=1.5");  // probability above 1
  expectError("dup=-0.1", "dup=-0.1");
  expectError("reorder=2:10ms", "reorder=2:10ms");
  expectError("reorder=0.1:-10ms", "hold-back");
  expectError("reorder=0.1:", "reorder=0.1:");
  expectError("loss=nan", "loss=nan");
  expectError("loss=abc", "loss=abc");
  expectError("loss=0.1x", "loss=0.1x");
  expectError("loss=", "expected a number");
  expectError("bogus=1", "unknown key 'bogus'");  // unknown key
  expectError("delay=1ms,Loss=0.1", "unknown key 'Loss'");
  expectError("garbage", "garbage");  // not key=value
  expectError("garbage", "key=value");
  expectError("jitter=gauss:5ms", "unknown jitter kind 'gauss'");
  expectError("jitter=uniform", "needs a parameter");
  expectError("jitter=uniform:abc", "jitter=uniform:abc");
  expectError("jitter=none:5ms", "takes no parameter");
  expectError("jitter=normal:-1ms", "jitter parameter");
  expectError("delay=1ms,delay=2ms", "given twice");
  expectError("loss=0.1,", "empty item");
  expectError(",loss=0.1", "empty item");
  expectError("loss=0.1,,dup=0.1", "empty item");
}

TEST(FaultSpecValidate, ChecksEveryField) {
  EXPECT_EQ(FaultSpec().validate(), "");
  const double inf = std::numeric_limits<double>::infinity();
  auto bad = [](FaultSpec s, const std::string& what) {
    const std::string err = s.validate();
    EXPECT_NE(err.find(what), std::string::npos) << err;
  };
  FaultSpec s;
  s.delay_s = inf;
  bad(s, "delay");
  s = FaultSpec();
  s.delay_s = 60.5;
  bad(s, "delay");
  s = FaultSpec();
  s.jitter = Jitter{JitterKind::kExponential, -0.1};
  bad(s, "jitter");
  s = FaultSpec();
  s.loss = -0.01;
  bad(s, "loss");
  s = FaultSpec();
  s.dup = 1.01;
  bad(s, "dup");
  s = FaultSpec();
  s.reorder = std::nan("");
  bad(s, "reorder");
  s = FaultSpec();
  s.reorder_s = -1;
  bad(s, "reorder hold-back");
  s = FaultSpec();
  s.delay_s = kMaxFaultDelay;
  s.loss = 1.0;
  EXPECT_EQ(s.validate(), "");
}

TEST(DelayQueue, ReleasesInTimeOrder) {
  auto rng = test::makeRng(15);
  DelayQueue<int> q;
  std::vector<double> times;
  const int n = 1000;
  for (int i = 0; i < n; ++i) {
    times.push_back(std::round(test::uniform(rng, 0.0, 10.0) * 100.0) / 100.0);  // with ties
    q.push(times.back(), i);
  }
  EXPECT_EQ(q.size(), static_cast<size_t>(n));
  EXPECT_EQ(q.nextRelease(), *std::min_element(times.begin(), times.end()));
  std::vector<int> order;
  double last = -1.0;
  for (double now = 0.0; now <= 10.0; now += 0.37) {
    const int released = q.popReady(now, [&](double release, int i) {
      EXPECT_LE(release, now);
      EXPECT_EQ(release, times[i]);
      EXPECT_GE(release, last);
      last = release;
      order.push_back(i);
    });
    EXPECT_GE(released, 0);
    EXPECT_GT(q.nextRelease(), now);
  }
  q.popReady(10.0, [&](int i) { order.push_back(i); });
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(q.nextRelease(), std::numeric_limits<double>::infinity());
  // The expected order: by release time, then by push order.
  std::vector<int> expected(n);
  for (int i = 0; i < n; ++i) expected[i] = i;
  std::stable_sort(expected.begin(), expected.end(),
                   [&](int a, int b) { return times[a] < times[b]; });
  EXPECT_EQ(order, expected);
}

TEST(DelayQueue, EqualReleaseTimesAreFirstInFirstOut) {
  DelayQueue<std::string> q;
  q.push(2.0, "c");
  q.push(1.0, "a");
  q.push(2.0, "d");
  q.push(1.0, "b");
  q.push(2.0, "e");
  q.push(3.0, "f");
  std::string out;
  EXPECT_EQ(q.popReady(0.5, [&](std::string s) { out += s; }), 0);
  EXPECT_EQ(q.popReady(1.0, [&](std::string s) { out += s; }), 2);  // release <= now
  EXPECT_EQ(out, "ab");
  EXPECT_EQ(q.nextRelease(), 2.0);
  EXPECT_EQ(q.popReady(2.5, [&](std::string s) { out += s; }), 3);
  EXPECT_EQ(out, "abcde");
  EXPECT_EQ(q.size(), 1u);
}

TEST(DelayQueue, CallbackMayPushAndNanIsReleasedAtOnce) {
  DelayQueue<int> q;
  q.push(1.0, 1);
  q.push(std::nan(""), 0);
  std::vector<int> out;
  // Released items re-queued for later are not released by the same call unless due.
  q.popReady(1.0, [&](int i) {
    out.push_back(i);
    if (i == 1) q.push(5.0, 2);
  });
  EXPECT_EQ(out, (std::vector<int>{0, 1}));
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.nextRelease(), 5.0);
}

TEST(DelayQueue, HoldsMoveOnlyItems) {
  DelayQueue<std::unique_ptr<int>> q;
  q.push(1.0, std::make_unique<int>(7));
  int got = 0;
  q.popReady(1.0, [&](std::unique_ptr<int> p) { got = *p; });
  EXPECT_EQ(got, 7);
}

TEST(Partition, ParsesAndCutsBothWaysInsideTheWindowOnly) {
  Partition p;
  ASSERT_EQ(parsePartition(" 3,0,1 @ 2-4.5", &p), "");
  EXPECT_EQ(p.group, (std::vector<int>{0, 1, 3}));
  EXPECT_DOUBLE_EQ(p.t0, 2.0);
  EXPECT_DOUBLE_EQ(p.t1, 4.5);
  EXPECT_TRUE(p.cuts(0, 2, 3.0));
  EXPECT_TRUE(p.cuts(2, 0, 3.0));
  EXPECT_FALSE(p.cuts(0, 1, 3.0));  // same side
  EXPECT_FALSE(p.cuts(2, 4, 3.0));  // same side (outside the group)
  EXPECT_FALSE(p.cuts(0, 2, 1.999));
  EXPECT_TRUE(p.cuts(0, 2, 2.0));
  EXPECT_FALSE(p.cuts(0, 2, 4.5));  // half-open window
}

TEST(Partition, RejectsBadTextAndLeavesTheOutputAlone) {
  Partition p;
  p.group = {7};
  for (const char* bad : {"", "0,1", "0,1@", "0,1@3", "0,1@4-3", "0,1@3-3", "a,1@1-2", "0,0@1-2",
                          "0,-1@1-2", "0,1.5@1-2", "0,,1@1-2", "0,1@nan-2", "0,1@1-inf",
                          "1000000@1-2"}) {
    EXPECT_NE(parsePartition(bad, &p), "") << bad;
    EXPECT_EQ(p.group, std::vector<int>{7}) << bad;
  }
}

TEST(IdList, ParsesSortsAndRejectsBadLists) {
  std::vector<int> ids = {7};
  ASSERT_EQ(parseIdList(" 9, 0,3 ", &ids), "");
  EXPECT_EQ(ids, (std::vector<int>{0, 3, 9}));
  for (const char* bad : {"", "0,,1", "0,0", "-1", "1.5", "x", "1000000", "0,1,"}) {
    std::vector<int> keep = {7};
    EXPECT_NE(parseIdList(bad, &keep), "") << bad;
    EXPECT_EQ(keep, std::vector<int>{7}) << bad;
  }
}

TEST(FaultShim, WithDelayQueueDeliversInReleaseOrder) {
  // The way the process layer uses the two: schedule each message, queue its copies, and pop
  // what is due at each step.
  FaultShim shim(parsed("delay=40ms,jitter=uniform:30ms,loss=0.1,dup=0.1,reorder=0.2:50ms"),
                 seedFor(16));
  DelayQueue<int> q;
  std::vector<std::pair<double, int>> delivered;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double now = handTime(k);
    q.popReady(now, [&](double t, int id) { delivered.emplace_back(t, id); });
    for (double t : shim.schedule(now)) q.push(t, k);
  }
  q.popReady(std::numeric_limits<double>::infinity(),
             [&](double t, int id) { delivered.emplace_back(t, id); });
  EXPECT_EQ(delivered.size(), shim.counters().delivered);
  EXPECT_TRUE(std::is_sorted(delivered.begin(), delivered.end(),
                             [](const auto& a, const auto& b) { return a.first < b.first; }));
}

}  // namespace
}  // namespace mader::sim
