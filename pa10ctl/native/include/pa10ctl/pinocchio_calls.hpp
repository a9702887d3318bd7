// pa10ctl native core: the Pinocchio calls (RNEA, ABA, CRBA, gravity, Coriolis, kinematics,
// energy, configuration difference/integration), with the argument types of libpinocchio's
// explicit instantiations, so that none of the algorithms is compiled here again.

#pragma once

#include <vector>

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/energy.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/algorithm/rnea.hpp"

#include "pa10ctl/fwd.hpp"

namespace pa10ctl {

// ============================================================================================
// The Pinocchio calls, with the argument types of libpinocchio's explicit instantiations
// (Eigen::Ref<const VectorXd>), so that none of the algorithms is compiled here again.
// ============================================================================================

using CRef = Eigen::Ref<const Vec>;

inline const Vec& rnea(const Model& m, Data& d, const Vec& q, const Vec& v, const Vec& a) {
  return pinocchio::rnea(m, d, CRef(q), CRef(v), CRef(a));
}
// ABA in its world-frame variant: the same dynamics as Convention::LOCAL to ~1e-13 (relative),
// ~20 % faster on the 6-DOF arm (3.7 against 4.5 us, measured in this binary); the Python
// loop calls the same variant
inline const Vec& aba(const Model& m, Data& d, const Vec& q, const Vec& v, const Vec& tau) {
  return pinocchio::aba(m, d, CRef(q), CRef(v), CRef(tau), pinocchio::Convention::WORLD);
}
// fext[i]: the external wrench on joint i's body, in joint i's frame (std::allocator: the
// library's instantiation)
using Forces = std::vector<pinocchio::Force>;
inline const Vec& aba(const Model& m, Data& d, const Vec& q, const Vec& v, const Vec& tau,
                      const Forces& fext) {
  return pinocchio::aba(m, d, CRef(q), CRef(v), CRef(tau), fext, pinocchio::Convention::WORLD);
}
inline const Mat& crba_upper(const Model& m, Data& d, const Vec& q) {
  return pinocchio::crba(m, d, CRef(q), pinocchio::Convention::LOCAL);
}
inline const Vec& gravity_torque(const Model& m, Data& d, const Vec& q) {
  return pinocchio::computeGeneralizedGravity(m, d, CRef(q));
}
inline const Mat& coriolis_matrix(const Model& m, Data& d, const Vec& q, const Vec& v) {
  return pinocchio::computeCoriolisMatrix(m, d, CRef(q), CRef(v));
}
inline void forward_kinematics(const Model& m, Data& d, const Vec& q, const Vec& v, const Vec& a) {
  pinocchio::forwardKinematics(m, d, CRef(q), CRef(v), CRef(a));
}
inline void forward_kinematics(const Model& m, Data& d, const Vec& q, const Vec& v) {
  pinocchio::forwardKinematics(m, d, CRef(q), CRef(v));
}
inline void forward_kinematics(const Model& m, Data& d, const Vec& q) {
  pinocchio::forwardKinematics(m, d, CRef(q));
}
inline void frames_forward_kinematics(const Model& m, Data& d, const Vec& q) {
  pinocchio::framesForwardKinematics(m, d, CRef(q));
}
inline double mechanical_energy(const Model& m, Data& d, const Vec& q, const Vec& v) {
  return pinocchio::computeMechanicalEnergy(m, d, CRef(q), CRef(v));
}
inline Vec difference(const Model& m, const Vec& q0, const Vec& q1) {
  Vec out(m.nv);
  pinocchio::difference(m, q0, q1, out);
  return out;
}
inline Vec integrate(const Model& m, const Vec& q, const Vec& dq) {
  Vec out(m.nq);
  pinocchio::integrate(m, q, dq, out);
  return out;
}

}  // namespace pa10ctl
