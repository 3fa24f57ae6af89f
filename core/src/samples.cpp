#include "mader/samples.hpp"

#include <cmath>
#include <sstream>

namespace mader {

const char* toString(Reject r) {
  switch (r) {
    case Reject::kNone: return "none";
    case Reject::kNonFinite: return "non_finite";
    case Reject::kBadTimes: return "bad_times";
    case Reject::kBadSizes: return "bad_sizes";
    case Reject::kTooLarge: return "too_large";
    case Reject::kBadKind: return "bad_kind";
    case Reject::kBadId: return "bad_id";
    case Reject::kBadHalfExtent: return "bad_half_extent";
    case Reject::kOutOfTime: return "out_of_time";
    case Reject::kForged: return "forged";
    case Reject::kCount: break;
  }
  return "unknown";
}

uint64_t RejectCounters::total() const {
  uint64_t t = 0;
  for (uint64_t c : counts) t += c;
  return t;
}

std::string RejectCounters::summary() const {
  std::ostringstream os;
  for (int i = 1; i < static_cast<int>(Reject::kCount); ++i) {
    if (counts[i] == 0) continue;
    if (os.tellp() > 0) os << " ";
    os << toString(static_cast<Reject>(i)) << "=" << counts[i];
  }
  return os.str();
}

Reject checkTrajectory(int id, uint64_t seq, double stamp, const double half_extent[3],
                       const double* times, uint32_t nt, const double* coeffs, uint32_t nc) {
  if (id < 0 || id >= kMaxId) return Reject::kBadId;
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(half_extent[k])) return Reject::kNonFinite;
  if (!std::isfinite(stamp)) return Reject::kNonFinite;
  if (std::abs(stamp) > kMaxAbsTime || seq > kMaxSeq) return Reject::kTooLarge;
  for (int k = 0; k < 3; ++k) {
    if (half_extent[k] < 0.0 || half_extent[k] > kMaxHalfExtent) return Reject::kBadHalfExtent;
  }
  if (nt < 2) return Reject::kBadSizes;
  if (nt - 1 > static_cast<uint32_t>(kMaxSampleSegments)) return Reject::kTooLarge;
  const uint32_t segments = nt - 1;
  if (nc != 12u * segments) return Reject::kBadSizes;
  if (times == nullptr || coeffs == nullptr) return Reject::kBadSizes;
  for (uint32_t i = 0; i < nt; ++i) {
    const double t = times[i];
    if (!std::isfinite(t)) return Reject::kNonFinite;
    if (std::abs(t) > kMaxAbsTime) return Reject::kTooLarge;
    if (i > 0 && !(t > times[i - 1])) return Reject::kBadTimes;
  }
  for (uint32_t i = 0; i < nc; ++i) {
    const double c = coeffs[i];
    if (!std::isfinite(c)) return Reject::kNonFinite;
    if (std::abs(c) > kMaxAbsCoeff) return Reject::kTooLarge;
  }
  return Reject::kNone;
}

std::vector<double> flatCoeffs(const PiecewisePolynomial& traj) {
  const int n = traj.numSegments();
  std::vector<double> out(12 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 4; ++c) out[12 * i + 4 * k + c] = traj.coeffs[i](k, c);
  return out;
}

void setFromFlat(const double* times, uint32_t nt, const double* coeffs, PiecewisePolynomial* traj) {
  const uint32_t segments = nt - 1;
  traj->times.assign(times, times + nt);
  traj->coeffs.resize(segments);
  for (uint32_t i = 0; i < segments; ++i)
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 4; ++c) traj->coeffs[i](k, c) = coeffs[12 * i + 4 * k + c];
}

Reject checkTiming(const TrajectorySample& m, double now) {
  if (!(m.stamp <= now + kMaxStampLead)) return Reject::kOutOfTime;
  if (m.kind == TrajectoryKind::kAgent && !m.traj.times.empty() &&
      std::fabs(m.traj.times.front() - m.stamp) > kMaxStartSkew)
    return Reject::kOutOfTime;
  return Reject::kNone;
}

}  // namespace mader
