#include "mader_monitor/flown.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "mader/polynomial.hpp"

namespace mader::monitor {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool keyLess(const CommittedTrajectory& a, const CommittedTrajectory& b) {
  return a.stamp < b.stamp || (a.stamp == b.stamp && a.seq < b.seq);
}

bool sameKey(const CommittedTrajectory& a, const CommittedTrajectory& b) {
  return a.stamp == b.stamp && a.seq == b.seq;
}

bool sameTrajectory(const PiecewisePolynomial& a, const PiecewisePolynomial& b) {
  if (a.times != b.times || a.coeffs.size() != b.coeffs.size()) return false;
  for (size_t i = 0; i < a.coeffs.size(); ++i) {
    if (a.coeffs[i] != b.coeffs[i]) return false;
  }
  return true;
}

FlownPath::Piece holdPiece(double begin, double end, const Vec3& p, int message) {
  FlownPath::Piece piece;
  piece.begin = begin;
  piece.end = end;
  piece.coeffs.col(3) = p;
  piece.hold = true;
  piece.message = message;
  return piece;
}

}  // namespace

std::string validate(const CommittedTrajectory& m) {
  if (!std::isfinite(m.stamp)) return "stamp is not finite";
  if (std::string e = m.traj.validate(); !e.empty()) return e;
  return {};
}

FlownPath::FlownPath(const Vec3& start) : start_(start) { rebuild(); }

std::string FlownPath::add(CommittedTrajectory m) {
  std::vector<std::string> errors;
  std::vector<CommittedTrajectory> one;
  one.push_back(std::move(m));
  addAll(std::move(one), &errors);
  return errors.front();
}

int FlownPath::addAll(std::vector<CommittedTrajectory> ms, std::vector<std::string>* errors) {
  std::vector<std::string> err(ms.size());
  std::vector<size_t> order;
  order.reserve(ms.size());
  for (size_t i = 0; i < ms.size(); ++i) {
    if (std::string e = validate(ms[i]); !e.empty()) {
      err[i] = e;
    } else {
      order.push_back(i);
    }
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return keyLess(ms[a], ms[b]); });
  for (size_t i : order) {
    auto it = std::lower_bound(messages_.begin(), messages_.end(), ms[i], keyLess);
    if (it != messages_.end() && sameKey(*it, ms[i])) {
      if (sameTrajectory(it->traj, ms[i].traj)) {
        ++duplicates_;
      } else {
        std::ostringstream os;
        os.precision(17);
        os << "a different trajectory with the same seq " << ms[i].seq << " and stamp "
           << ms[i].stamp << " is already held";
        err[i] = os.str();
      }
      continue;
    }
    messages_.insert(it, std::move(ms[i]));
  }
  rebuild();
  int rejected = 0;
  for (const std::string& e : err) rejected += e.empty() ? 0 : 1;
  if (errors != nullptr) *errors = std::move(err);
  return rejected;
}

void FlownPath::rebuild() {
  pieces_.clear();
  const int M = static_cast<int>(messages_.size());
  pieces_.push_back(holdPiece(-kInf, M == 0 ? kInf : messages_.front().stamp, start_, -1));
  for (int k = 0; k < M; ++k) {
    const double a = messages_[k].stamp;
    const double b = k + 1 < M ? messages_[k + 1].stamp : kInf;
    if (!(b > a)) continue;  // superseded at once (same stamp, higher seq)
    const PiecewisePolynomial& T = messages_[k].traj;
    const double t0 = T.times.front(), tm = T.times.back();
    if (a < t0) pieces_.push_back(holdPiece(a, std::min(b, t0), T.coeffs.front().col(3), k));
    if (b > t0 && a < tm) {
      for (int i = T.segmentAt(std::max(a, t0)); i < T.numSegments() && T.times[i] < b; ++i) {
        const double sa = std::max(a, T.times[i]);
        const double sb = std::min(b, T.times[i + 1]);
        if (!(sb > sa)) continue;
        Piece p;
        p.begin = sa;
        p.end = sb;
        p.t_ref = T.times[i];
        p.h = T.times[i + 1] - T.times[i];
        p.coeffs = T.coeffs[i];
        p.hold = false;
        p.message = k;
        pieces_.push_back(p);
      }
    }
    if (b > tm) {
      pieces_.push_back(holdPiece(std::max(a, tm), b, T.coeffs.back().rowwise().sum(), k));
    }
  }
}

int FlownPath::pieceAt(double t) const {
  auto it = std::upper_bound(pieces_.begin() + 1, pieces_.end(), t,
                             [](double x, const Piece& p) { return x < p.begin; });
  return static_cast<int>(it - pieces_.begin()) - 1;
}

Vec3 FlownPath::evalPiece(int i, double t, int deriv) const {
  const Piece& p = pieces_[i];
  if (p.hold) return deriv == 0 ? Vec3(p.coeffs.col(3)) : Vec3::Zero();
  return p.coeffs * cubicWeights((t - p.t_ref) / p.h, p.h, deriv);
}

const CommittedTrajectory* FlownPath::activeAt(double t) const {
  const int m = pieces_[pieceAt(t)].message;
  return m < 0 ? nullptr : &messages_[m];
}

std::vector<double> FlownPath::breakpoints(double t0, double t1) const {
  std::vector<double> out;
  if (!std::isfinite(t0) || !std::isfinite(t1) || t1 < t0) return out;
  out.push_back(t0);
  for (int i = pieceAt(t0) + 1; i < static_cast<int>(pieces_.size()); ++i) {
    const double b = pieces_[i].begin;
    if (!(b < t1)) break;
    if (b > out.back()) out.push_back(b);
  }
  if (t1 > out.back()) out.push_back(t1);
  return out;
}

void FlownPath::boundingBox(double t0, double t1, Vec3* lo, Vec3* hi) const {
  *lo = Vec3::Constant(kInf);
  *hi = Vec3::Constant(-kInf);
  auto include = [&](const Vec3& p) {
    *lo = lo->cwiseMin(p);
    *hi = hi->cwiseMax(p);
  };
  for (int i = pieceAt(t0); i < static_cast<int>(pieces_.size()); ++i) {
    const Piece& p = pieces_[i];
    if (p.begin > t1) break;
    const double sa = std::max(t0, p.begin), sb = std::min(t1, p.end);
    include(evalPiece(i, sa, 0));
    if (p.hold) continue;
    include(evalPiece(i, sb, 0));
    // The extrema of each axis inside: where its velocity changes sign.
    const double ua = (sa - p.t_ref) / p.h, ub = (sb - p.t_ref) / p.h;
    for (int k = 0; k < 3; ++k) {
      std::vector<double> us;
      if (ub > ua) signChanges(derivative(segmentAxis(p.coeffs, k)), ua, ub, &us);
      for (double u : us) {
        const double t = p.t_ref + p.h * u;
        if (t > sa && t < sb) include(evalPiece(i, t, 0));
      }
    }
  }
}

}  // namespace mader::monitor
