// The separating-plane linear program (docs/design.md#replanning, step 5):
//   find (n, d) with  n.c + d >= 1 for every c in C  and  n.q + d <= -1 for every q in Q.
// The margin of 1 replaces the strict inequalities and rules out n = 0. Solved with GLPK's
// dual simplex; one problem object is kept and resized between calls. separate() asks the
// dedicated solver of max_margin.hpp first and solves with GLPK only when it has no answer.
#pragma once

#include "mader/types.hpp"

struct glp_prob;

namespace mader {

class SeparatorLP {
 public:
  SeparatorLP();
  ~SeparatorLP();
  SeparatorLP(const SeparatorLP&) = delete;
  SeparatorLP& operator=(const SeparatorLP&) = delete;

  // True when C and Q are linearly separable with the margin above; the plane is written
  // to `plane` (if not null). Points are columns. Non-finite input returns false.
  bool separate(const Points3& C, const Points3& Q, Plane* plane);
  bool separate(const Points3& C, const Mat34& Q, Plane* plane) {
    return separate(C, Points3(Q), plane);
  }
  // The same LP by GLPK alone (what separate() falls back on). False for an empty C or Q.
  bool separateGlpk(const Points3& C, const Points3& Q, Plane* plane);

  // The maximum-margin plane: maximize t subject to n.c + d >= t, n.q + d <= -t, |n_k| <= 1.
  // When t > 0 the plane is returned rescaled by 1/t, so that it meets the margin-1 form above
  // with the gap split evenly; `margin` (if not null) receives t. Returns false when the
  // sets are not strictly separable.
  bool separateMaxMargin(const Points3& C, const Points3& Q, Plane* plane, double* margin);

  long numSolves() const { return num_solves_; }

 private:
  void resizeRows(glp_prob* lp, int* rows, int need);
  glp_prob* lp_;
  glp_prob* mm_ = nullptr;
  int mm_rows_ = 0;
  int rows_ = 0;
  long num_solves_ = 0;
};

}  // namespace mader
