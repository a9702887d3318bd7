// pa10ctl native core: small linear algebra. The symmetric matrix of Pinocchio's upper triangle
// (CRBA), and x = A^{-1} b for a 6x6 A by LU with partial pivoting on fixed-size storage (the
// operation order of Eigen's PartialPivLU and LAPACK's getrf/getrs).

#pragma once

#include <cmath>
#include <utility>

#include "pa10ctl/fwd.hpp"

namespace pa10ctl {

// Symmetric matrix from Pinocchio's upper triangle (crba, computeMinverse fill only that).
template <typename M>
Mat symmetric_from_upper(const M& upper) {
  Mat out = upper;
  out.template triangularView<Eigen::StrictlyLower>() = out.transpose();
  return out;
}

// x = A^{-1} b for a 6x6 A: LU with partial pivoting, the steps (and the operation order) of
// Eigen's PartialPivLU and of LAPACK's getrf/getrs, on fixed-size storage: PartialPivLU<Mat6>
// runs them on dynamic-size blocks, at ~0.7 us per task-space step.
inline Vec6 solve6(Mat6 A, Vec6 b) {
  for (int k = 0; k < 6; ++k) {
    int p = k;  // pivot: the first largest |A(i, k)|, i >= k
    for (int i = k + 1; i < 6; ++i)
      if (std::abs(A(i, k)) > std::abs(A(p, k))) p = i;
    if (p != k) {
      A.row(k).swap(A.row(p));
      std::swap(b[k], b[p]);
    }
    for (int i = k + 1; i < 6; ++i) {  // eliminate below the pivot, L y = P b on the way
      const double l = A(i, k) / A(k, k);
      for (int j = k + 1; j < 6; ++j) A(i, j) -= l * A(k, j);
      b[i] -= l * b[k];
    }
  }
  for (int j = 5; j >= 0; --j) {  // U x = y, column by column
    b[j] /= A(j, j);
    for (int i = 0; i < j; ++i) b[i] -= A(i, j) * b[j];
  }
  return b;
}

}  // namespace pa10ctl
