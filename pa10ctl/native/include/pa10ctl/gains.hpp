// pa10ctl native core: gains. K x for an (n, n) symmetric gain; a diagonal gain is applied
// element-wise (same numbers). Joint space (n, n), task space (6, 6), admittance (3, 3).

#pragma once

#include "pa10ctl/errors.hpp"
#include "pa10ctl/fwd.hpp"

namespace pa10ctl {

template <int N>
struct GainN {
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  Matrix K;
  Vector d;
  bool diagonal = false;

  GainN() = default;
  explicit GainN(const Mat& k) : K(checked(k)), d(K.diagonal()) {
    diagonal = (K - Matrix(d.asDiagonal())).cwiseAbs().maxCoeff() == 0.0;
  }
  static const Mat& checked(const Mat& k) {
    if (N != Eigen::Dynamic) check_shape("gain", k, N, N);
    return k;
  }
  template <typename V>
  Vector operator*(const V& x) const {
    if (diagonal) return d.cwiseProduct(x);
    return K * x;
  }
};
using Gain = GainN<Eigen::Dynamic>;  // joint space (n, n)
using Gain6 = GainN<6>;              // task space
using Gain3 = GainN<3>;              // admittance (translation)

}  // namespace pa10ctl
