// What one agent actually flew, rebuilt from its committed trajectory messages (see
// docs/runtime.md): from time t on an agent flies its latest committed trajectory with stamp <= t
// (latest by stamp, ties broken by the higher sequence number); before its first message it
// sits at its start position. A trajectory holds its first point before its first breakpoint
// and its last point after its last one.
//
// The flown path is kept as a list of pieces, each one cubic (or a hold) over a half-open time
// interval, so that checks can be exact per piece. Evaluation uses the message's own
// coefficients and breakpoints with the same arithmetic as PiecewisePolynomial::eval, so a path
// rebuilt from a log that round-trips the doubles evaluates to the same bits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mader/piecewise.hpp"
#include "mader/types.hpp"

namespace mader::monitor {

// One committed trajectory message of one agent.
struct CommittedTrajectory {
  std::int64_t seq = 0;  // per-sender sequence number
  double stamp = 0.0;    // publication time (simulation s)
  PiecewisePolynomial traj;
};

// Empty when usable: finite stamp and a trajectory that passes PiecewisePolynomial::validate.
std::string validate(const CommittedTrajectory& m);

class FlownPath {
 public:
  // On [begin, end) the path is coeffs [u^3 u^2 u 1]^T with u = (t - t_ref) / h, or the
  // constant coeffs.col(3) (zero velocity and acceleration) when `hold` is set. The first piece
  // begins at -inf and the last one ends at +inf.
  struct Piece {
    double begin = 0.0;
    double end = 0.0;
    double t_ref = 0.0;
    double h = 1.0;
    Mat34 coeffs = Mat34::Zero();
    bool hold = true;
    int message = -1;  // index into messages(); -1 for the rest at the start
  };

  explicit FlownPath(const Vec3& start = Vec3::Zero());

  // Adds one message; returns an empty string on success, else why it was rejected (invalid
  // stamp or trajectory, or a different trajectory under the same (stamp, seq) as one already
  // held). An exact duplicate of a held message is accepted and ignored. Messages may come in
  // any order.
  std::string add(CommittedTrajectory m);
  // Adds many messages and rebuilds the pieces once. Returns the number rejected; errors, when
  // given, receives one entry per input message (empty for the accepted ones).
  int addAll(std::vector<CommittedTrajectory> ms, std::vector<std::string>* errors = nullptr);

  const Vec3& start() const { return start_; }
  // The accepted messages, sorted by (stamp, seq).
  const std::vector<CommittedTrajectory>& messages() const { return messages_; }
  // Exact duplicates that were ignored.
  int duplicates() const { return duplicates_; }
  const std::vector<Piece>& pieces() const { return pieces_; }

  // Index of the piece that holds t (the one with begin <= t < end); t must not be NaN.
  int pieceAt(double t) const;
  // deriv 0..3 of piece i at t (the piece's polynomial, also outside [begin, end)).
  Vec3 evalPiece(int i, double t, int deriv) const;

  Vec3 eval(double t, int deriv = 0) const { return evalPiece(pieceAt(t), t, deriv); }
  Vec3 position(double t) const { return eval(t, 0); }
  Vec3 velocity(double t) const { return eval(t, 1); }
  Vec3 acceleration(double t) const { return eval(t, 2); }

  // The message flown at t (nullptr before the first message).
  const CommittedTrajectory* activeAt(double t) const;

  // t0, every piece boundary (trajectory switch, polynomial breakpoint, start or end of a hold)
  // strictly inside (t0, t1), and t1, increasing. Between two consecutive entries the path is a
  // single cubic. Empty when t1 < t0 or either is not finite; {t0} when t0 == t1.
  std::vector<double> breakpoints(double t0, double t1) const;

  // Exact axis-aligned bounds of the position over [t0, t1] (t0 <= t1, both finite), from the
  // ends of every piece and the stationary points of its cubics.
  void boundingBox(double t0, double t1, Vec3* lo, Vec3* hi) const;

 private:
  void rebuild();

  Vec3 start_;
  std::vector<CommittedTrajectory> messages_;
  std::vector<Piece> pieces_;
  int duplicates_ = 0;
};

}  // namespace mader::monitor
