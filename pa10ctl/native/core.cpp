// pa10ctl native core: the shipped control laws and the simulation loop on Pinocchio.
//
// One translation unit, only the algorithm headers it uses. The Python package validates every
// input before it reaches this file (same typed errors as the Python path); the bindings check
// again every array they are handed against the sizes of the model it belongs to (a wrong size,
// dtype or layout raises pa10ctl.errors.InputError, never reads or writes past an array), and
// what only the running code can see is checked where it happens (a singular ZYZ rate matrix, a
// diverging state).
//
// Conventions (as in the Python package):
//   * the tool wrench h = [f; mu] [N, N m] is what the tool exerts on the environment, world
//     frame at the tool point; the robot feels -J^T h (thesis eq. 2.37);
//   * task coordinates x = [p; o], o = ZYZ angles (thesis eqs. 2.11-2.13) or the SO(3) log error;
//   * Jacobians are LOCAL_WORLD_ALIGNED at the tool frame, linear rows first.

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/Eigenvalues>

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/energy.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/jacobian.hpp"
#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "pinocchio/multibody.hpp"
#include "pinocchio/spatial.hpp"

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <Python.h>

namespace nb = nanobind;
using namespace nb::literals;

namespace pa10ctl {

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using SE3 = pinocchio::SE3;
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr auto LWA = pinocchio::LOCAL_WORLD_ALIGNED;
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kZyzDegenerate = 1e-12;  // sin(theta) below which phi = 0 (as pa10ctl.spatial)

// A control law met a point where it is undefined (raised as pa10ctl.errors.SingularityError).
struct Singular : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A refused argument: raises pa10ctl.errors.InputError(argument, expected, received) (the
// package's one error for bad input) from the binding that was handed it.
[[noreturn]] void refuse(const std::string& argument, const std::string& expected,
                         const std::string& received) {
  nb::object error = nb::module_::import_("pa10ctl.errors")
                         .attr("InputError")(argument, expected, received);
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());
  throw nb::python_error();
}

// `value` must have `expected` entries (`what`: what they are, for the message).
void check_size(const std::string& argument, Eigen::Index size, Eigen::Index expected,
                const std::string& what) {
  if (size != expected)
    refuse(argument, "a vector of " + std::to_string(expected) + " " + what,
           "size " + std::to_string(size));
}

// `m` must be rows x cols.
template <typename M>
void check_shape(const std::string& argument, const M& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols)
    refuse(argument, "a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix",
           "shape (" + std::to_string(m.rows()) + ", " + std::to_string(m.cols()) + ")");
}

// A time law code of pa10ctl.native.law_code.
void check_law(int law) {
  if (law < 0 || law > 2) refuse("law", "0 (linear), 1 (cubic) or 2 (quintic)", std::to_string(law));
}

// 0 <= index < count.
void check_index(const std::string& argument, long long index, long long count) {
  if (index < 0 || index >= count)
    refuse(argument, "an index from 0 to " + std::to_string(count - 1),
           std::to_string(index));
}

// ============================================================================================
// The Pinocchio calls, with the argument types of libpinocchio's explicit instantiations
// (Eigen::Ref<const VectorXd>), so that none of the algorithms is compiled here again.
// ============================================================================================

using CRef = Eigen::Ref<const Vec>;

const Vec& rnea(const Model& m, Data& d, const Vec& q, const Vec& v, const Vec& a) {
  return pinocchio::rnea(m, d, CRef(q), CRef(v), CRef(a));
}
// ABA in its world-frame variant: the same dynamics as Convention::LOCAL to ~1e-13 (relative),
// ~20 % faster on the 6-DOF arm (3.7 against 4.5 us, measured in this binary); the Python
// loop calls the same variant
const Vec& aba(const Model& m, Data& d, const Vec& q, const Vec& v, const Vec& tau) {
  return pinocchio::aba(m, d, CRef(q), CRef(v), CRef(tau), pinocchio::Convention::WORLD);
}
// fext[i]: the external wrench on joint i's body, in joint i's frame (std::allocator: the
// library's instantiation)
using Forces = std::vector<pinocchio::Force>;
const Vec& aba(const Model& m, Data& d, const Vec& q, const Vec& v, const Vec& tau,
               const Forces& fext) {
  return pinocchio::aba(m, d, CRef(q), CRef(v), CRef(tau), fext, pinocchio::Convention::WORLD);
}
const Mat& crba_upper(const Model& m, Data& d, const Vec& q) {
  return pinocchio::crba(m, d, CRef(q), pinocchio::Convention::LOCAL);
}
const Vec& gravity_torque(const Model& m, Data& d, const Vec& q) {
  return pinocchio::computeGeneralizedGravity(m, d, CRef(q));
}
const Mat& coriolis_matrix(const Model& m, Data& d, const Vec& q, const Vec& v) {
  return pinocchio::computeCoriolisMatrix(m, d, CRef(q), CRef(v));
}
void forward_kinematics(const Model& m, Data& d, const Vec& q, const Vec& v, const Vec& a) {
  pinocchio::forwardKinematics(m, d, CRef(q), CRef(v), CRef(a));
}
void forward_kinematics(const Model& m, Data& d, const Vec& q, const Vec& v) {
  pinocchio::forwardKinematics(m, d, CRef(q), CRef(v));
}
void forward_kinematics(const Model& m, Data& d, const Vec& q) {
  pinocchio::forwardKinematics(m, d, CRef(q));
}
void frames_forward_kinematics(const Model& m, Data& d, const Vec& q) {
  pinocchio::framesForwardKinematics(m, d, CRef(q));
}
double mechanical_energy(const Model& m, Data& d, const Vec& q, const Vec& v) {
  return pinocchio::computeMechanicalEnergy(m, d, CRef(q), CRef(v));
}
Vec difference(const Model& m, const Vec& q0, const Vec& q1) {
  Vec out(m.nv);
  pinocchio::difference(m, q0, q1, out);
  return out;
}
Vec integrate(const Model& m, const Vec& q, const Vec& dq) {
  Vec out(m.nq);
  pinocchio::integrate(m, q, dq, out);
  return out;
}

// ============================================================================================
// The model: a pinocchio::Model rebuilt from the Python one (joints, placements, inertias,
// frames, armature, gravity, limits), so that the URDF/TOML path stays in Python.
// ============================================================================================

SE3 placement_from_row(const RowMat& rows, Eigen::Index i) {
  // a row: R (3x3, row-major) then p (3)
  Mat3 R;
  R << rows(i, 0), rows(i, 1), rows(i, 2), rows(i, 3), rows(i, 4), rows(i, 5), rows(i, 6),
      rows(i, 7), rows(i, 8);
  return SE3(R, Vec3(rows(i, 9), rows(i, 10), rows(i, 11)));
}

pinocchio::Inertia inertia_from_row(const RowMat& rows, Eigen::Index i) {
  // a row: mass, centre of mass (3), rotational inertia at the centre of mass (3x3 row-major)
  Mat3 I;
  I << rows(i, 4), rows(i, 5), rows(i, 6), rows(i, 7), rows(i, 8), rows(i, 9), rows(i, 10),
      rows(i, 11), rows(i, 12);
  return pinocchio::Inertia(rows(i, 0), Vec3(rows(i, 1), rows(i, 2), rows(i, 3)), I);
}

pinocchio::JointModel joint_model(const std::string& kind, const Vec3& axis) {
  if (kind == "JointModelRX") return pinocchio::JointModelRX();
  if (kind == "JointModelRY") return pinocchio::JointModelRY();
  if (kind == "JointModelRZ") return pinocchio::JointModelRZ();
  if (kind == "JointModelRevoluteUnaligned") return pinocchio::JointModelRevoluteUnaligned(axis);
  if (kind == "JointModelRUBX") return pinocchio::JointModelRUBX();
  if (kind == "JointModelRUBY") return pinocchio::JointModelRUBY();
  if (kind == "JointModelRUBZ") return pinocchio::JointModelRUBZ();
  if (kind == "JointModelPX") return pinocchio::JointModelPX();
  if (kind == "JointModelPY") return pinocchio::JointModelPY();
  if (kind == "JointModelPZ") return pinocchio::JointModelPZ();
  if (kind == "JointModelPrismaticUnaligned") return pinocchio::JointModelPrismaticUnaligned(axis);
  throw std::invalid_argument("pa10ctl native core: unsupported joint type " + kind);
}

// The rows of a model as pa10ctl.native.build_model hands them over, checked against each other
// (one row per joint and per frame, indices in range, limit vectors of the model's sizes).
Model model_from_rows(const std::vector<std::string>& kinds, const RowMat& axes,
                      const std::vector<int>& parents, const RowMat& placements,
                      const std::vector<std::string>& names, const RowMat& inertias,
                      const std::vector<std::string>& frame_names,
                      const std::vector<int>& frame_joints, const std::vector<int>& frame_parents,
                      const std::vector<int>& frame_types, const RowMat& frame_placements,
                      const RowMat& frame_inertias, const Vec& armature, const Vec6& gravity,
                      const Vec& effort, const Vec& velocity, const Vec& lower,
                      const Vec& upper) {
  const auto n = static_cast<Eigen::Index>(kinds.size());
  const auto f = static_cast<Eigen::Index>(frame_names.size());
  check_shape("axes", axes, n, 3);
  check_shape("placements", placements, n, 12);
  check_shape("inertias", inertias, n, 13);
  check_size("parents", static_cast<Eigen::Index>(parents.size()), n, "joint parents");
  check_size("names", static_cast<Eigen::Index>(names.size()), n, "joint names");
  check_shape("frame_placements", frame_placements, f, 12);
  check_shape("frame_inertias", frame_inertias, f, 13);
  check_size("frame_joints", static_cast<Eigen::Index>(frame_joints.size()), f, "frame joints");
  check_size("frame_parents", static_cast<Eigen::Index>(frame_parents.size()), f,
             "frame parents");
  check_size("frame_types", static_cast<Eigen::Index>(frame_types.size()), f, "frame types");
  Model model;
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    check_index("parents", parents[i], static_cast<long long>(i) + 1);  // an earlier joint
    const Vec3 axis = axes.row(k).transpose();
    const auto id = model.addJoint(static_cast<pinocchio::JointIndex>(parents[i]),
                                   joint_model(kinds[i], axis), placement_from_row(placements, k),
                                   names[i]);
    model.inertias[id] = inertia_from_row(inertias, k);
  }
  for (std::size_t i = 0; i < frame_names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    check_index("frame_joints", frame_joints[i], model.njoints);
    check_index("frame_parents", frame_parents[i], f + 1);  // a frame of the model
    const int type = frame_types[i];
    if (type != pinocchio::OP_FRAME && type != pinocchio::JOINT &&
        type != pinocchio::FIXED_JOINT && type != pinocchio::BODY && type != pinocchio::SENSOR)
      refuse("frame_types", "Pinocchio frame types (1, 2, 4, 8 or 16)", std::to_string(type));
    pinocchio::Frame frame(frame_names[i], static_cast<pinocchio::JointIndex>(frame_joints[i]),
                           static_cast<pinocchio::FrameIndex>(frame_parents[i]),
                           placement_from_row(frame_placements, k),
                           static_cast<pinocchio::FrameType>(type),
                           inertia_from_row(frame_inertias, k));
    model.addFrame(frame, false);  // the joint inertias above already hold the bodies
  }
  check_size("armature", armature.size(), model.nv, "armatures (nv)");
  check_size("effort", effort.size(), model.nv, "effort limits (nv)");
  check_size("velocity", velocity.size(), model.nv, "velocity limits (nv)");
  check_size("lower", lower.size(), model.nq, "lower position limits (nq)");
  check_size("upper", upper.size(), model.nq, "upper position limits (nq)");
  model.armature = armature;
  model.gravity = pinocchio::Motion(gravity);
  model.upperEffortLimit = effort;
  model.lowerEffortLimit = -effort;
  model.upperVelocityLimit = velocity;
  model.lowerVelocityLimit = -velocity;
  model.lowerPositionLimit = lower;
  model.upperPositionLimit = upper;
  return model;
}

struct NativeModel {
  Model model;

  NativeModel(const NativeModel&) = delete;  // shared by pointer (ModelPtr), never copied
  NativeModel& operator=(const NativeModel&) = delete;
  explicit NativeModel(Model m) : model(std::move(m)) {}

  // New values (gravity, inertias, placements, armature, limits) for the same structure: every
  // controller sharing this model sees them at its next step (their Data depend only on the
  // structure). A different structure is refused: build a new controller for it.
  void assign(const Model& m) {
    bool same = m.nq == model.nq && m.nv == model.nv && m.njoints == model.njoints &&
                m.nframes == model.nframes;
    for (pinocchio::JointIndex j = 1; same && j < static_cast<pinocchio::JointIndex>(m.njoints);
         ++j)
      same = m.parents[j] == model.parents[j] &&
             m.joints[j].shortname() == model.joints[j].shortname();
    for (std::size_t i = 0; same && i < m.frames.size(); ++i)
      same = m.frames[i].parentJoint == model.frames[i].parentJoint;
    if (!same)
      refuse("robot.model", "the structure the native model was built with (the same joints "
             "and frames); build a new controller for another model", "another structure");
    model = m;
  }
};
using ModelPtr = std::shared_ptr<NativeModel>;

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
Vec6 solve6(Mat6 A, Vec6 b) {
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

// ============================================================================================
// References (the shipped trajectories of pa10ctl.trajectory, evaluated natively)
// ============================================================================================

enum class Law { Linear = 0, Cubic = 1, Quintic = 2 };

// Normalised path coordinate (s, ds/dt, d2s/dt2) of a rest-to-rest time law, right-continuous.
Eigen::Vector3d time_law(Law law, double t, double T) {
  if (t < 0.0) return {0.0, 0.0, 0.0};
  if (t >= T) return {1.0, 0.0, 0.0};
  const double tau = t / T;
  switch (law) {
    case Law::Quintic:  // s = 10 tau^3 - 15 tau^4 + 6 tau^5
      return {tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau),
              30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / T,
              60.0 * tau * (1.0 - 3.0 * tau + 2.0 * tau * tau) / (T * T)};
    case Law::Cubic:  // s = 3 tau^2 - 2 tau^3
      return {tau * tau * (3.0 - 2.0 * tau), 6.0 * tau * (1.0 - tau) / T,
              (6.0 - 12.0 * tau) / (T * T)};
    default:
      return {tau, 1.0 / T, 0.0};
  }
}

// Joint reference: a constant configuration, a polynomial rest-to-rest motion, or cubic via points.
struct JointReference {
  enum Kind { Hold = 0, Polynomial = 1, ViaPoints = 2 } kind = Hold;
  Vec q0, delta;             // Hold: q0; Polynomial: q(t) = q0 + delta s(t - start)
  double duration = 1.0, start = 0.0;
  Law law = Law::Quintic;
  Vec times;                 // ViaPoints: knot times, coefficients per segment (rows)
  Mat a0, a1, a2, a3;

  void evaluate(double t, Vec& q, Vec& v, Vec& a) const {
    if (kind == Hold) {
      q = q0;
      v.setZero();
      a.setZero();
    } else if (kind == Polynomial) {
      const Eigen::Vector3d s = time_law(law, t - start, duration);
      q = delta * s[0] + q0;
      v = delta * s[1];
      a = delta * s[2];
    } else {
      const Eigen::Index last = times.size() - 1;
      if (t <= times[0] || t >= times[last]) {
        q = t <= times[0] ? a0.row(0).transpose() : q0;  // q0 holds the last point here
        v.setZero();
        a.setZero();
        return;
      }
      Eigen::Index k = 0;
      while (k + 1 < last && times[k + 1] <= t) ++k;
      const double tau = t - times[k];
      q = a0.row(k).transpose() +
          tau * (a1.row(k).transpose() + tau * (a2.row(k).transpose() + tau * a3.row(k).transpose()));
      v = a1.row(k).transpose() + tau * (2.0 * a2.row(k).transpose() + 3.0 * tau * a3.row(k).transpose());
      a = 2.0 * a2.row(k).transpose() + 6.0 * tau * a3.row(k).transpose();
    }
  }
};

struct CartesianReference {
  Vec3 position = Vec3::Zero(), velocity = Vec3::Zero(), acceleration = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Vec3 angular_velocity = Vec3::Zero(), angular_acceleration = Vec3::Zero();
};

// A straight tool line at constant orientation (pa10ctl.trajectory.CartesianLine).
struct CartesianLine {
  Vec3 p0 = Vec3::Zero(), delta = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  double duration = 1.0, start = 0.0;
  Law law = Law::Cubic;

  void evaluate(double t, CartesianReference& out) const {
    const Eigen::Vector3d s = time_law(law, t - start, duration);
    out.position = delta * s[0] + p0;
    out.velocity = delta * s[1];
    out.acceleration = delta * s[2];
    out.rotation = rotation;
    out.angular_velocity.setZero();
    out.angular_acceleration.setZero();
  }
};

// ============================================================================================
// Gains: K x for an (n, n) symmetric gain; a diagonal gain is applied element-wise (same numbers)
// ============================================================================================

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

// ============================================================================================
// ZYZ Euler angles and the rate matrix T(phi) (thesis eq. 2.11, corrected)
//   omega = T(phi) phidot,  T = [[0, -s_phi, c_phi s_theta], [0, c_phi, s_phi s_theta],
//                                 [1, 0, c_theta]]
// ============================================================================================

double wrap1(double a) { return a <= -kPi ? a + kTwoPi : a; }

// (phi, theta, psi), theta in [0, pi], phi = 0 at the representation singularity.
Vec3 zyz_angles(const Mat3& R) {
  const double s_theta = std::hypot(R(0, 2), R(1, 2));
  if (s_theta < kZyzDegenerate) {
    if (R(2, 2) > 0.0) return {0.0, 0.0, wrap1(std::atan2(R(1, 0), R(0, 0)))};
    return {0.0, kPi, wrap1(std::atan2(R(1, 0), -R(0, 0)))};
  }
  return {wrap1(std::atan2(R(1, 2), R(0, 2))), std::atan2(s_theta, R(2, 2)),
          wrap1(std::atan2(R(2, 1), -R(2, 0)))};
}

struct ZyzRate {
  double cp = 1.0, sp = 0.0, ct = 0.0, st = 1.0;
  ZyzRate() = default;
  ZyzRate(double phi, double theta)
      : cp(std::cos(phi)), sp(std::sin(phi)), ct(std::cos(theta)), st(std::sin(theta)) {}

  Mat3 T() const {
    Mat3 m;
    m << 0.0, -sp, cp * st, 0.0, cp, sp * st, 1.0, 0.0, ct;
    return m;
  }
  // phidot = T^{-1} omega (eq. 2.12); singular at sin(theta) = 0
  Vec3 solve(const Vec3& w) const {
    if (st == 0.0)
      throw Singular("the ZYZ rate matrix T(phi) is singular (theta = 0 or pi); "
                     "use orientation='log'");
    const double dpsi = (cp * w[0] + sp * w[1]) / st;
    return {w[2] - ct * dpsi, -sp * w[0] + cp * w[1], dpsi};
  }
  // Tdot(phi, phidot) phidot
  Vec3 dot_rates(const Vec3& d) const {
    return {-cp * d[0] * d[1] + (-sp * st * d[0] + cp * ct * d[1]) * d[2],
            -sp * d[0] * d[1] + (cp * st * d[0] + sp * ct * d[1]) * d[2], -st * d[1] * d[2]};
  }
};

double wrap_pi(double e) { return e - kTwoPi * std::nearbyint(e / kTwoPi); }

// ============================================================================================
// Controllers
// ============================================================================================

struct Controller {
  ModelPtr robot;
  Data data;
  int nq, nv;
  Vec monitor;
  Vec3 reference_position, reference_velocity;
  Vec reference_q, reference_v;

  Controller(ModelPtr r, int n_monitor)
      : robot(std::move(r)), data(robot->model), nq(robot->model.nq), nv(robot->model.nv),
        monitor(Vec::Zero(n_monitor)),
        reference_position(Vec3::Constant(std::numeric_limits<double>::quiet_NaN())),
        reference_velocity(Vec3::Constant(std::numeric_limits<double>::quiet_NaN())),
        reference_q(Vec::Constant(nq, std::numeric_limits<double>::quiet_NaN())),
        reference_v(Vec::Constant(nv, std::numeric_limits<double>::quiet_NaN())) {}
  // not copyable: a controller owns its Data (and the bindings then instantiate no copy of
  // Pinocchio's Data, which spares the compiler the joint-variant copies)
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;
  virtual ~Controller() = default;
  const Model& model() const { return robot->model; }
  virtual void reset(const Vec& q, const Vec& v) {}
  virtual void compute(double t, const Vec& q, const Vec& v, const Vec6& h, Vec& tau) = 0;
  // the Pinocchio calls of one step, alone (the bench's floor)
  virtual void pinocchio_calls(const Vec& q, const Vec& v) = 0;

  // q_des - q on the configuration manifold
  Vec difference(const Vec& q, const Vec& q_des) const {
    if (nq == nv) return q_des - q;
    return pa10ctl::difference(model(), q, q_des);
  }
};

// --- joint space ------------------------------------------------------------------------------

// What the joint-space laws share: the reference, the tracking errors and two gains, set by
// one constructor (each law below is then its compute() alone).
struct JointSpaceController : Controller {
  JointReference trajectory;
  Gain kp, kd;     // K_P [N m/rad] (Slotine-Li: Lambda [1/s]), K_D [N m s/rad]
  Vec a_d, e, de;  // reference acceleration, e = q_d - q, e' = qdot_d - qdot
  Vec work;        // the law's joint-space vector (alpha, qdd_r), allocated once

  JointSpaceController(ModelPtr r, JointReference traj, const Mat& kp_, const Mat& kd_)
      : Controller(std::move(r), 0), trajectory(std::move(traj)), kp(kp_), kd(kd_),
        a_d(Vec::Zero(nv)), e(Vec::Zero(nv)), de(Vec::Zero(nv)), work(Vec::Zero(nv)) {
    check_size("reference q0", trajectory.q0.size(), nq, "joint values (nq)");
    if (trajectory.kind == JointReference::Polynomial)
      check_size("reference delta", trajectory.delta.size(), nq, "joint values (nq)");
    if (trajectory.kind == JointReference::ViaPoints)
      check_shape("reference a0", trajectory.a0, trajectory.a0.rows(), nq);
    check_shape("kp", kp_, nv, nv);
    check_shape("kd", kd_, nv, nv);
    reference_q = Vec::Zero(nq);
    reference_v = Vec::Zero(nv);
    if (trajectory.kind == JointReference::Hold) reference_q = trajectory.q0;
  }
  void track(double t, const Vec& q, const Vec& v) {
    trajectory.evaluate(t, reference_q, reference_v, a_d);
    if (nq == nv) e = reference_q - q;
    else pinocchio::difference(model(), q, reference_q, e);  // on the configuration manifold
    de = reference_v - v;
  }
};

// Computed torque (thesis eqs. 4.3/4.4): u = B(q) alpha + n(q, qdot),
// alpha = qdd_d + K_D e' + K_P e.
struct JointInverseDynamics : JointSpaceController {
  using JointSpaceController::JointSpaceController;

  void compute(double t, const Vec& q, const Vec& v, const Vec6& h, Vec& tau) override {
    track(t, q, v);
    work = a_d + kp * e + kd * de;           // alpha (4.4)
    tau = rnea(model(), data, q, v, work);   // (4.3): B alpha + n, armature in B
  }
  void pinocchio_calls(const Vec& q, const Vec& v) override { rnea(model(), data, q, v, a_d); }
};

// PD + gravity compensation: u = K_P e + K_D e' + g(q).
struct PDGravity : JointSpaceController {
  using JointSpaceController::JointSpaceController;

  void compute(double t, const Vec& q, const Vec& v, const Vec6& h, Vec& tau) override {
    track(t, q, v);
    tau = gravity_torque(model(), data, q) + kp * e + kd * de;
  }
  void pinocchio_calls(const Vec& q, const Vec& v) override { gravity_torque(model(), data, q); }
};

// Slotine-Li (thesis eqs. 3.12-3.13): qdot_r = qdot_d + Lambda e, s = qdot - qdot_r,
// u = B qdd_r + C qdot_r + g - K_D s = rnea(q, qdot, qdd_r) - C s - K_D s.
// Lambda is passed where the other laws take K_P.
struct SlotineLi : JointSpaceController {
  using JointSpaceController::JointSpaceController;

  void compute(double t, const Vec& q, const Vec& v, const Vec6& h, Vec& tau) override {
    const Gain& lam = kp;
    track(t, q, v);
    const Vec s = -(de + lam * e);           // s = qdot - qdot_r
    work = a_d + lam * de;                   // qdd_r
    const Mat& C = coriolis_matrix(model(), data, q, v);
    tau = rnea(model(), data, q, v, work) - C * s - kd * s;
  }
  void pinocchio_calls(const Vec& q, const Vec& v) override {
    coriolis_matrix(model(), data, q, v);
    rnea(model(), data, q, v, a_d);
  }
};

// --- task space -------------------------------------------------------------------------------

enum class Orientation { Zyz = 0, Log = 1 };

// What the operational-space laws share: tool kinematics, pose error and the map from a desired
// task acceleration to joint accelerations (thesis eq. 2.35), with the sigma_min monitor, the
// damped least squares and the null-space posture (see pa10ctl.control.task_space).
struct TaskSpaceController : Controller {
  CartesianLine trajectory;
  Orientation orientation;
  double damping, damping_threshold, sigma_watch;
  int sigma_every, sigma_countdown = 0;
  pinocchio::FrameIndex frame_id;
  bool redundant, has_posture;
  Vec posture, zero;
  Gain posture_kp, posture_kd;
  CartesianReference ref;
  bool zyz_ref_known = false, zyz_ref_singular = false;
  Vec3 zyz_ref = Vec3::Zero();
  // per step
  Vec6 e, de, xdd_ref, drift;
  Mat6x J;
  Vec alpha;  // the joint acceleration of eq. 2.35
  // redundant arms: B, its Cholesky factorisation, B^{-1} J^T, the posture acceleration
  Mat B, MJt;
  Eigen::LLT<Mat> B_llt;
  Vec a0;
  Vec3 position, velocity, zyz_drift;
  Mat3 rotation;
  ZyzRate zyz;

  TaskSpaceController(ModelPtr r, int n_monitor, CartesianLine traj, int orientation_,
                      double damping_, double damping_threshold_, bool has_posture_,
                      const Vec& posture_, const Mat& posture_kp_, const Mat& posture_kd_,
                      int sigma_every_, double sigma_watch_, int frame)
      : Controller(std::move(r), n_monitor), trajectory(traj),
        orientation(static_cast<Orientation>(orientation_)), damping(damping_),
        damping_threshold(damping_threshold_), sigma_watch(sigma_watch_),
        sigma_every(sigma_every_), frame_id(static_cast<pinocchio::FrameIndex>(frame)),
        redundant(nv > 6), has_posture(has_posture_), posture(posture_), zero(Vec::Zero(nv)),
        posture_kp(posture_kp_), posture_kd(posture_kd_), e(Vec6::Zero()), de(Vec6::Zero()),
        xdd_ref(Vec6::Zero()), drift(Vec6::Zero()), J(Mat6x::Zero(6, nv)), alpha(Vec::Zero(nv)),
        B(Mat::Zero(nv, nv)), MJt(Mat::Zero(nv, 6)), B_llt(nv), a0(Vec::Zero(nv)),
        position(Vec3::Zero()), velocity(Vec3::Zero()), zyz_drift(Vec3::Zero()),
        rotation(Mat3::Identity()) {
    if (orientation_ != 0 && orientation_ != 1)
      refuse("orientation", "0 (zyz) or 1 (log)", std::to_string(orientation_));
    if (sigma_every_ < 1)
      refuse("sigma_every", "a whole number of control steps >= 1", std::to_string(sigma_every_));
    check_index("frame", frame, robot->model.nframes);
    check_size("posture", posture_.size(), nq, "joint values (nq)");
    check_shape("posture_kp", posture_kp_, nv, nv);
    check_shape("posture_kd", posture_kd_, nv, nv);
  }

  void reset(const Vec& q, const Vec& v) override {
    if (!has_posture) {
      posture = q;
      has_posture = true;
    }
    sigma_countdown = 0;
  }

  // Reference, tool kinematics, pose error e = x_d - x and its rate at (t, q, qdot).
  void update(double t, const Vec& q, const Vec& v) {
    const Model& m = model();
    trajectory.evaluate(t, ref);
    reference_position = ref.position;
    reference_velocity = ref.velocity;
    forward_kinematics(m, data, q, v, zero);
    pinocchio::computeJointJacobians(m, data);
    const SE3& oMf = pinocchio::updateFramePlacement(m, data, frame_id);
    J.setZero();
    pinocchio::getFrameJacobian(m, data, frame_id, LWA, J);
    const pinocchio::Motion twist = pinocchio::getFrameVelocity(m, data, frame_id, LWA);
    drift = pinocchio::getFrameClassicalAcceleration(m, data, frame_id, LWA).toVector();  // Jdot qdot
    position = oMf.translation();
    rotation = oMf.rotation();
    velocity = twist.linear();
    const Vec3 omega = twist.angular();
    e.head<3>() = ref.position - position;
    de.head<3>() = ref.velocity - velocity;
    xdd_ref.head<3>() = ref.acceleration;
    if (orientation == Orientation::Zyz) {
      update_zyz(omega);
    } else {
      monitor[1] = std::numeric_limits<double>::quiet_NaN();
      e.tail<3>() = pinocchio::log3(Mat3(ref.rotation * rotation.transpose()));
      de.tail<3>() = ref.angular_velocity - omega;
      xdd_ref.tail<3>() = ref.angular_acceleration;
    }
  }

  // ZYZ rows of e, e', xdd_ref (thesis eqs. 2.11-2.13)
  void update_zyz(const Vec3& omega) {
    const Vec3 phi = zyz_angles(rotation);
    zyz = ZyzRate(phi[0], phi[1]);
    const Vec3 phidot = zyz.solve(omega);                   // phidot = T^{-1} omega (2.12)
    zyz_drift = zyz.dot_rates(phidot);                      // Tdot phidot
    monitor[1] = zyz.st;
    // the shipped line has a constant orientation: phidot_d = phidd_d = 0, angles once
    if (!zyz_ref_known) {
      zyz_ref = zyz_angles(ref.rotation);
      zyz_ref_singular = std::sin(zyz_ref[1]) == 0.0;
      zyz_ref_known = true;
    }
    if (zyz_ref_singular) ZyzRate(zyz_ref[0], zyz_ref[1]).solve(Vec3::Zero());  // raises
    xdd_ref.tail<3>().setZero();
    for (int i = 0; i < 3; ++i) e[3 + i] = wrap_pi(zyz_ref[i] - phi[i]);
    de.tail<3>() = -phidot;
  }

  // the calls of update() and joint_acceleration() and the final rnea
  void pinocchio_calls(const Vec& q, const Vec& v) override {
    const Model& m = model();
    forward_kinematics(m, data, q, v, zero);
    pinocchio::computeJointJacobians(m, data);
    pinocchio::updateFramePlacement(m, data, frame_id);
    pinocchio::getFrameJacobian(m, data, frame_id, LWA, J);
    pinocchio::getFrameVelocity(m, data, frame_id, LWA);
    pinocchio::getFrameClassicalAcceleration(m, data, frame_id, LWA);
    if (redundant) crba_upper(m, data, q);
    rnea(m, data, q, v, zero);
  }

  // h_A = T_A^T h (thesis eq. 2.45)
  Vec6 task_wrench(const Vec6& h) const {
    if (orientation == Orientation::Log) return h;
    Vec6 out;
    out << h.head<3>(), zyz.T().transpose() * h.tail<3>();
    return out;
  }

  // sigma_min of J and the DLS damping lambda^2 (Chiaverini 1997)
  double lambda2() {
    if (damping == 0.0) {
      sigma_countdown -= 1;
      if (sigma_countdown < 0 || monitor[0] < sigma_watch) {
        monitor[0] = sigma_min();
        sigma_countdown = sigma_every - 1;
      }
      monitor[2] = 0.0;
      return 0.0;
    }
    const double s = sigma_min();
    monitor[0] = s;
    double lam2 = 0.0;
    if (s < damping_threshold)
      lam2 = damping * damping * (1.0 - (s / damping_threshold) * (s / damping_threshold));
    monitor[2] = std::sqrt(lam2);
    return lam2;
  }
  // smallest singular value of J: sqrt of the smallest eigenvalue of J J^T (6x6, symmetric).
  // Its rounding error is ~eps sigma_max^2 / sigma_min, so sigma_min * dsigma stays ~1e-16 and
  // the DLS damping lambda^2 = d^2 (1 - (sigma/eps)^2) is as exact as with an SVD (the Python
  // law's), at a fraction of the cost.
  double sigma_min() const {
    const Mat6 JJt = J * J.transpose();
    Eigen::SelfAdjointEigenSolver<Mat6> eig(JJt, Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(eig.eigenvalues()[0], 0.0));
  }

  // Solve J_A alpha = xdd - Jdot_A qdot (eq. 2.35), in geometric form
  // J alpha = [pdd; T phidd + Tdot phidot] - Jdot qdot.
  const Vec& joint_acceleration(const Vec& q, const Vec& v, const Vec6& xdd) {
    Vec6 b;
    if (orientation == Orientation::Zyz) {
      b << xdd.head<3>() - drift.head<3>(),
          (zyz.T() * xdd.tail<3>() + zyz_drift) - drift.tail<3>();
    } else {
      b = xdd - drift;
    }
    const double lam2 = lambda2();
    if (!redundant) {
      if (lam2 > 0.0) {
        // damped least squares: alpha = J^T (J J^T + lambda^2 I)^{-1} b
        const Mat6 A = J * J.transpose() + lam2 * Mat6::Identity();
        alpha = J.transpose() * solve6(A, b);
      } else {
        alpha = solve6(J, b);
      }
      return alpha;
    }
    // redundant: alpha = Jbar b + (I - Jbar J) alpha_0,
    // Jbar = B^{-1} J^T (J B^{-1} J^T + lambda^2 I)^{-1} (Khatib 1987)
    // B^{-1} J^T by a Cholesky factorisation of B = crba(q) (symmetric positive definite)
    B = crba_upper(model(), data, q);
    B.triangularView<Eigen::StrictlyLower>() = B.transpose();
    B_llt.compute(B);
    MJt = B_llt.solve(J.transpose());
    const Mat6 Lambda_inv = J * MJt + lam2 * Mat6::Identity();
    if (!has_posture) {
      posture = q;
      has_posture = true;
    }
    a0 = posture_kp * difference(q, posture) - posture_kd * v;
    alpha = MJt * solve6(Lambda_inv, b - J * a0) + a0;
    return alpha;
  }
};

// Cartesian computed torque (thesis eq. 2.35): alpha = J_A^{-1}(xdd_d + K_D e' + K_P e - Jdot_A
// qdot), u = B alpha + n (eq. 4.3).
struct OperationalSpace : TaskSpaceController {
  Gain6 kp, kd;
  template <typename... A>
  OperationalSpace(const Mat& kp_, const Mat& kd_, A&&... a)
      : TaskSpaceController(std::forward<A>(a)...), kp(kp_), kd(kd_) {}

  void compute(double t, const Vec& q, const Vec& v, const Vec6& h, Vec& tau) override {
    update(t, q, v);
    const Vec6 xdd = xdd_ref + kd * de + kp * e;
    tau = rnea(model(), data, q, v, joint_acceleration(q, v, xdd));
  }
};

// Impedance, with force measurement (eqs. 2.48/2.49) or without (eq. 2.42):
//   alpha = J_A^{-1} M_d^{-1} (M_d xdd_d + K_D e' + K_P e - M_d Jdot_A qdot [- h_A])
//   u = B alpha + n [+ J^T h]
struct Impedance : TaskSpaceController {
  Gain6 md_inv, kd, kp;
  bool force_measurement;
  template <typename... A>
  Impedance(const Mat& md, const Mat& kd_, const Mat& kp_, bool fm, A&&... a)
      : TaskSpaceController(std::forward<A>(a)...), md_inv(Mat(Gain6::checked(md).inverse())), kd(kd_), kp(kp_),
        force_measurement(fm) {}

  void compute(double t, const Vec& q, const Vec& v, const Vec6& h, Vec& tau) override {
    update(t, q, v);
    Vec6 f = kd * de + kp * e;
    if (force_measurement) f -= task_wrench(h);                      // - h_A (2.49)
    const Vec6 xdd = md_inv * f + xdd_ref;                           // (2.49)
    tau = rnea(model(), data, q, v, joint_acceleration(q, v, xdd));  // (2.48)
    if (force_measurement) tau += J.transpose() * h;                 // + J^T h (2.48)
  }
};

// Admittance: M_a xdd_c + D_a(|xd_c|) xd_c + K_a (x_c - x_d) = f_ext = -h_f, integrated at the
// control rate (semi-implicit Euler), tracked by an inner eq.-2.35 loop (+ J^T h, as eq. 2.48).
struct Admittance : TaskSpaceController {
  Gain3 ma_inv, ka;
  Gain6 kp_inner, kd_inner;
  // D_a(s) = d_low + (d_high - d_low) exp(-s / speed_scale); a constant: d_high = d_low
  double d_high, d_low, speed_scale;
  bool compensate_force;
  Vec3 x_c = Vec3::Zero(), xd_c = Vec3::Zero(), xdd_c = Vec3::Zero();
  bool started = false;
  double t_prev = 0.0;

  template <typename... A>
  Admittance(const Mat& ma, double d_high_, double d_low_, double speed_scale_, const Mat& ka_,
             const Mat& kp_inner_, const Mat& kd_inner_, bool compensate, A&&... a)
      : TaskSpaceController(std::forward<A>(a)...), ma_inv(Mat(Gain3::checked(ma).inverse())), ka(ka_),
        kp_inner(kp_inner_), kd_inner(kd_inner_), d_high(d_high_), d_low(d_low_),
        speed_scale(speed_scale_), compensate_force(compensate) {}

  void reset(const Vec& q, const Vec& v) override {
    TaskSpaceController::reset(q, v);
    frames_forward_kinematics(model(), data, q);
    x_c = data.oMf[frame_id].translation();
    xd_c.setZero();
    xdd_c.setZero();
    started = false;
  }

  double damping_at(double speed) const {
    if (d_high == d_low) return d_low;
    return d_low + (d_high - d_low) * std::exp(-speed / speed_scale);
  }

  void compute(double t, const Vec& q, const Vec& v, const Vec6& h, Vec& tau) override {
    if (!started) {
      reset(q, v);
      started = true;
      t_prev = t;
    }
    const double dt = t - t_prev;
    t_prev = t;
    update(t, q, v);
    const double d_a = damping_at(xd_c.norm());
    monitor[3] = d_a;
    const Vec3 force = -h.head<3>() - d_a * xd_c - ka * (x_c - ref.position);
    xdd_c = ma_inv * force;
    if (dt > 0.0) {
      xd_c += xdd_c * dt;
      x_c += xd_c * dt;
    }
    reference_position = x_c;
    reference_velocity = xd_c;
    // inner loop on x_c (position rows); orientation rows keep the trajectory's error
    e.head<3>() = x_c - position;
    de.head<3>() = xd_c - velocity;
    Vec6 xdd;
    xdd << xdd_c, xdd_ref.tail<3>();
    xdd += kd_inner * de + kp_inner * e;
    tau = rnea(model(), data, q, v, joint_acceleration(q, v, xdd));
    if (compensate_force) tau += J.transpose() * h;
  }
};


// ============================================================================================
// Simulation: environments, force sensor, plant (ABA with armature), integrators, loop
// ============================================================================================

// The wrench h the tool exerts on the environment (pa10ctl.simulation.environment), world frame.
struct Environment {
  enum Kind { Prescribed = 0, Wall = 1, Human = 2 } kind = Prescribed;
  // Prescribed: h(t) = full * ramp(t), ramp linear from t_start to t_full
  Vec6 full = Vec6::Zero();
  double t_start = 0.0, t_full = 1.0;
  // Wall: f = max(0, K_e delta + D_e n . pdot) n for delta = n . (p - p_wall) > 0
  Vec3 point = Vec3::Zero(), normal = Vec3::UnitZ();
  double stiffness = 0.0, damping = 0.0;
  // Human: h = K_h (p - p_g(t)) + D_h (pdot - pdot_g(t))
  CartesianLine goal;
  CartesianReference goal_ref;

  bool needs_state() const { return kind != Prescribed; }

  void wrench(double t, const Vec3& p, const Vec3& pdot, Vec6& h) {
    h.setZero();
    if (kind == Prescribed) {
      double ramp = 0.0;
      if (t >= t_full) ramp = 1.0;
      else if (t > t_start) ramp = (t - t_start) / (t_full - t_start);
      h = full * ramp;
    } else if (kind == Wall) {
      const double delta = normal.dot(p - point);
      if (delta > 0.0) {
        const double fn = stiffness * delta + damping * normal.dot(pdot);
        if (fn > 0.0) h.head<3>() = fn * normal;
      }
    } else {
      goal.evaluate(t, goal_ref);
      h.head<3>() = stiffness * (p - goal_ref.position) + damping * (pdot - goal_ref.velocity);
    }
  }
};
using EnvironmentPtr = std::shared_ptr<Environment>;

// qdd = ABA(q, qdot, tau, f_ext) (thesis eq. 2.37, B(q) qdd + C qdot + g = tau - J^T h; armature
// in B), with its own Data. The robot feels -h at the tool point; ABA takes it as the external
// force on the tool's joint, expressed in that joint's frame, which is the same as subtracting
// its joint torque J^T h, without a frame Jacobian at every stage.
struct Plant {
  const Model& model;
  Data data;
  pinocchio::FrameIndex fid;
  pinocchio::JointIndex joint;  // the tool frame's parent joint
  Vec3 tool_in_joint;           // the tool point in that joint's frame [m] (constant)
  Environment* env;
  Vec6 h = Vec6::Zero();
  double h_time = std::numeric_limits<double>::quiet_NaN();
  Forces fext;                                // zero but at `joint`
  Vec k1, k2, k3, k4, v2, v3, v4, qs, dq;  // RK4 stages, allocated once

  Plant(const Model& m, int frame, Environment* e)
      : model(m), data(m), fid(static_cast<pinocchio::FrameIndex>(frame)),
        joint(m.frames[fid].parentJoint), tool_in_joint(m.frames[fid].placement.translation()),
        env(e), fext(static_cast<std::size_t>(m.njoints), pinocchio::Force::Zero()),
        k1(Vec::Zero(m.nv)), k2(k1), k3(k1), k4(k1), v2(k1), v3(k1), v4(k1),
        qs(Vec::Zero(m.nq)), dq(k1) {}

  // fext[joint] = the wrench -h on the robot at (t, q, qdot); false while h = 0
  bool external_force(double t, const Vec& q, const Vec& v) {
    if (env->needs_state()) {
      forward_kinematics(model, data, q, v);
      const SE3& oMf = pinocchio::updateFramePlacement(model, data, fid);
      const Vec3 pdot = pinocchio::getFrameVelocity(model, data, fid, LWA).linear();
      env->wrench(t, oMf.translation(), pdot, h);
    } else if (!(t == h_time)) {  // a time-only wrench: once per distinct stage time
      env->wrench(t, Vec3::Zero(), Vec3::Zero(), h);
      h_time = t;
    }
    if (h.isZero(0.0)) return false;  // no wrench (before a force ramp, off the wall)
    if (!env->needs_state()) forward_kinematics(model, data, q);  // the joint placements
    // -h acts at the tool point, world axes: seen from the joint, a frame rotated by R_joint^T
    // at the lever tool_in_joint
    const SE3 joint_M_tool(data.oMi[joint].rotation().transpose(), tool_in_joint);
    fext[joint] = joint_M_tool.act(pinocchio::Force(Vec6(-h)));
    return true;
  }

  // out = qdd = ABA(q, qdot, tau, -h at the tool)
  void acceleration(double t, const Vec& q, const Vec& v, const Vec& tau, Vec& out) {
    if (env != nullptr && external_force(t, q, v)) out = aba(model, data, q, v, tau, fext);
    else out = aba(model, data, q, v, tau);
  }

  // out = q (+) dq on the configuration manifold (out must not be q)
  void advance(const Vec& q, const Vec& step, Vec& out) const {
    if (model.nq == model.nv) out = q + step;
    else pinocchio::integrate(model, q, step, out);
  }

  // classical Runge-Kutta 4 on (q, qdot), in place
  void rk4(double t, double dt, Vec& q, Vec& v, const Vec& tau) {
    const double h2 = 0.5 * dt;
    acceleration(t, q, v, tau, k1);
    v2 = k1 * h2 + v;
    dq = v * h2;
    advance(q, dq, qs);
    acceleration(t + h2, qs, v2, tau, k2);
    v3 = k2 * h2 + v;
    dq = v2 * h2;
    advance(q, dq, qs);
    acceleration(t + h2, qs, v3, tau, k3);
    v4 = k3 * dt + v;
    dq = v3 * dt;
    advance(q, dq, qs);
    acceleration(t + dt, qs, v4, tau, k4);
    // q (+) dt/6 (v + 2 v2 + 2 v3 + v4),  qdot += dt/6 (k1 + 2 k2 + 2 k3 + k4)
    dq = (((v2 + v3) * 2.0 + v) + v4) * (dt / 6.0);
    advance(q, dq, qs);
    q = qs;
    v += (((k2 + k3) * 2.0 + k1) + k4) * (dt / 6.0);
  }

  // semi-implicit (symplectic) Euler, in place
  void euler(double t, double dt, Vec& q, Vec& v, const Vec& tau) {
    acceleration(t, q, v, tau, k1);
    v += k1 * dt;
    dq = v * dt;
    advance(q, dq, qs);
    q = qs;
  }
};

// Where a run stopped (status 0: it ran to the end).
struct RunResult {
  int status = 0;  // 0 done, 1 sensor fault, 2 controller raised, 3 non-finite torque,
                   // 4 kinetic energy, 5 non-finite state
  int step = 0, joint = -1, rows = 0;
  double time = 0.0, kinetic_energy = 0.0;
  std::string message;
  Vec6 wrench_measured = Vec6::Zero();
};

template <typename T>
using Out = nb::ndarray<T, nb::c_contig, nb::device::cpu>;

struct Log {
  Out<double> t, q, v, q_des, v_des, tau, tau_command, tool_position, tool_position_des,
      tool_velocity, tool_velocity_des, tool_rotation, wrench, wrench_measured, energy, monitor;
  Out<bool> saturated;
};

int first_non_finite(const Vec& x) {
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i])) return static_cast<int>(i);
  return -1;
}

// The fixed-step loop of pa10ctl.simulation.simulate, with the same order of operations:
// sample (kinematics, environment, sensor) -> control -> saturation -> log -> divergence check
// -> integrate the control period in `sub` steps of `dt` with the torque held (ZOH).
RunResult run(const NativeModel& robot, Controller* controller, EnvironmentPtr environment,
              int frame, Vec q, Vec v, int n_ctrl, int sub, double dt, double control_dt,
              bool rk4, bool has_sensor, const RowMat& noise, bool has_filter, double filter_a,
              bool saturate, const Vec& limits, double max_kinetic_energy, Log log,
              nb::object progress, int check_every) {
  const Model& m = robot.model;
  const int nq = m.nq, nv = m.nv;
  Environment* env = environment ? environment.get() : nullptr;
  Plant plant(m, frame, env);
  Data d_log(m);
  const auto fid = static_cast<pinocchio::FrameIndex>(frame);
  Vec tau_cmd = Vec::Zero(nv), tau = Vec::Zero(nv);
  Vec6 h = Vec6::Zero(), h_meas = Vec6::Zero(), y = Vec6::Zero();
  bool filter_started = false;
  const int n_monitor = controller ? static_cast<int>(controller->monitor.size()) : 0;
  const int every = std::max(1, n_ctrl / 100);
  RunResult r;
  double* const log_t = log.t.data();
  double *log_q = log.q.data(), *log_v = log.v.data(), *log_qd = log.q_des.data(),
         *log_vd = log.v_des.data(), *log_tau = log.tau.data(), *log_tc = log.tau_command.data(),
         *log_p = log.tool_position.data(), *log_pd = log.tool_position_des.data(),
         *log_vel = log.tool_velocity.data(), *log_veld = log.tool_velocity_des.data(),
         *log_R = log.tool_rotation.data(), *log_h = log.wrench.data(),
         *log_hm = log.wrench_measured.data(), *log_e = log.energy.data(),
         *log_mon = log.monitor.data();
  bool* log_sat = log.saturated.data();
  auto put = [](double* dst, const auto& x) {
    for (Eigen::Index i = 0; i < x.size(); ++i) dst[i] = x[i];
  };

  for (int k = 0; k <= n_ctrl; ++k) {
    const double t = k * control_dt;
    if (check_every > 0 && k % check_every == 0 && PyErr_CheckSignals() != 0)
      throw nb::python_error();  // Ctrl-C: KeyboardInterrupt, as in the Python loop
    // sample: kinematics, environment, sensor
    forward_kinematics(m, d_log, q, v);
    const SE3& oMf = pinocchio::updateFramePlacement(m, d_log, fid);
    const Vec3 vel = pinocchio::getFrameVelocity(m, d_log, fid, LWA).linear();
    if (env != nullptr) env->wrench(t, oMf.translation(), vel, h);
    if (has_sensor) {
      h_meas = h + noise.row(k).transpose();  // the noise stream is drawn in Python
      if (has_filter) {
        if (!filter_started) {
          y = h_meas;
          filter_started = true;
        } else {
          y += filter_a * (h_meas - y);  // first-order low-pass
        }
        h_meas = y;
      }
    } else {
      h_meas = h;
    }
    if (!std::isfinite(h_meas.sum())) {
      r.status = 1; r.step = k; r.time = t; r.rows = k; r.wrench_measured = h_meas;
      return r;
    }
    if (controller != nullptr) {
      try {
        controller->compute(t, q, v, h_meas, tau_cmd);
      } catch (const std::exception& exc) {
        r.status = 2; r.step = k; r.time = t; r.rows = k; r.message = exc.what();
        return r;
      }
    }
    if (!std::isfinite(tau_cmd.sum())) {
      r.status = 3; r.step = k; r.time = t; r.rows = k; r.joint = first_non_finite(tau_cmd);
      return r;
    }
    if (saturate) {
      tau = tau_cmd.cwiseMax(-limits).cwiseMin(limits);
      for (int i = 0; i < nv; ++i) log_sat[k * nv + i] = tau[i] != tau_cmd[i];
    } else {
      tau = tau_cmd;
    }
    log_t[k] = t;
    put(log_q + k * nq, q);
    put(log_v + k * nv, v);
    put(log_tau + k * nv, tau);
    put(log_tc + k * nv, tau_cmd);
    put(log_p + k * 3, oMf.translation());
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = oMf.rotation();
    put(log_R + k * 9, Eigen::Map<const Eigen::Matrix<double, 9, 1>>(R.data()));
    put(log_vel + k * 3, vel);
    if (controller != nullptr) {
      put(log_pd + k * 3, controller->reference_position);
      put(log_veld + k * 3, controller->reference_velocity);
      put(log_qd + k * nq, controller->reference_q);
      put(log_vd + k * nv, controller->reference_v);
      put(log_mon + k * n_monitor, controller->monitor);
    }
    put(log_h + k * 6, h);
    put(log_hm + k * 6, h_meas);
    // kinetic (rotors/armature included) + potential energy, on the kinematics sampled above
    log_e[k] = pinocchio::computeMechanicalEnergy(m, d_log);
    const double ke = d_log.kinetic_energy;
    if (ke > max_kinetic_energy) {
      Eigen::Index j;
      v.cwiseAbs().maxCoeff(&j);
      r.status = 4; r.step = k; r.time = t; r.rows = k + 1; r.joint = static_cast<int>(j);
      r.kinetic_energy = ke;
      return r;
    }
    if (!progress.is_none() && k % every == 0) progress(static_cast<double>(k) / n_ctrl);
    if (k == n_ctrl) break;
    for (int j = 0; j < sub; ++j) {
      if (rk4) plant.rk4(t + j * dt, dt, q, v, tau);
      else plant.euler(t + j * dt, dt, q, v, tau);
    }
    if (!std::isfinite(q.sum() + v.sum())) {
      int joint = first_non_finite(v);
      if (joint < 0 && nq == nv) joint = first_non_finite(q);
      r.status = 5; r.step = k + 1; r.time = t + control_dt; r.rows = k + 1; r.joint = joint;
      return r;
    }
  }
  r.rows = n_ctrl + 1;
  return r;
}

// --- bench: the Pinocchio calls of each step, back to back, and the step itself -----------

// CPU time of this thread [us] per call of f, n calls back to back: other jobs on a shared
// machine do not count (the step and its floor are measured the same way)
double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}
template <typename F>
double time_us(int n, F&& f) {
  f();  // warm up (first-touch of the work arrays)
  const double t0 = thread_cpu_us();
  for (int i = 0; i < n; ++i) f();
  return (thread_cpu_us() - t0) / n;
}

}  // namespace pa10ctl

// ============================================================================================
// Bindings
// ============================================================================================

using namespace pa10ctl;

namespace {

JointReference make_joint_reference(int kind, const Vec& q0, const Vec& delta, double duration,
                                    double start, int law, const Vec& times, const Mat& a0,
                                    const Mat& a1, const Mat& a2, const Mat& a3) {
  if (kind < 0 || kind > 2) refuse("kind", "0 (hold), 1 (polynomial) or 2 (via points)",
                                   std::to_string(kind));
  check_law(law);
  if (kind == 1) check_size("delta", delta.size(), q0.size(), "joint values (the size of q0)");
  if (kind == 2) {
    if (times.size() < 2) refuse("times", "at least 2 knot times", std::to_string(times.size()));
    for (const Mat* a : {&a0, &a1, &a2, &a3})
      check_shape("a0, a1, a2, a3", *a, times.size() - 1, q0.size());
  }
  JointReference r;
  r.kind = static_cast<JointReference::Kind>(kind);
  r.q0 = q0;
  r.delta = delta;
  r.duration = duration;
  r.start = start;
  r.law = static_cast<Law>(law);
  r.times = times;
  r.a0 = a0;
  r.a1 = a1;
  r.a2 = a2;
  r.a3 = a3;
  return r;
}

CartesianLine make_line(const Vec3& p0, const Vec3& delta, const Mat3& R, double duration,
                        double start, int law) {
  check_law(law);
  CartesianLine l;
  l.p0 = p0;
  l.delta = delta;
  l.rotation = R;
  l.duration = duration;
  l.start = start;
  l.law = static_cast<Law>(law);
  return l;
}

// an environment of `kind`, its parameters set by `set`
template <typename F>
EnvironmentPtr make_environment(Environment::Kind kind, F&& set) {
  auto e = std::make_shared<Environment>();
  e->kind = kind;
  set(*e);
  return e;
}

void check_state(const Model& m, const Vec& q, const Vec& v) {
  check_size("q", q.size(), m.nq, "joint values (nq)");
  check_size("v", v.size(), m.nv, "joint velocities (nv)");
}

// The arrays of one control step, as NumPy hands them: float64, one-dimensional, C-contiguous
// (`out` also writable), of the controller's sizes. Anything else is refused by
// pa10ctl.native.refuse_step_array (InputError naming the argument, what was expected and what
// was received) before a byte is read or written.
using StepIn = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using StepOut = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

template <typename A>
A step_array(nb::handle value, const char* argument, int size, bool writable) {
  A a;
  if (!nb::try_cast(value, a, false) || a.shape(0) != static_cast<std::size_t>(size)) {
    nb::module_::import_("pa10ctl.native").attr("refuse_step_array")(argument, value, size,
                                                                    writable);
    throw std::logic_error("pa10ctl.native.refuse_step_array returned");  // it always raises
  }
  return a;
}

// f(model, data, q, v, x) on a new Data, once q, v and x (`argument`: nv `what`) are checked.
template <typename F>
auto dynamics_call(const NativeModel& s, const Vec& q, const Vec& v, const Vec& x,
                  const char* argument, const char* what, F&& f) {
  check_state(s.model, q, v);
  check_size(argument, x.size(), s.model.nv, what);
  Data d(s.model);
  return f(s.model, d, q, v, x);
}

// The log arrays of a run: `rows` rows of `width` values each (pa10ctl.simulation.SimLog).
template <typename T>
void check_log(const char* argument, const Out<T>& a, int rows, int width) {
  const auto expected = static_cast<std::size_t>(rows) * static_cast<std::size_t>(width);
  if (a.size() != expected)
    refuse(std::string("log.") + argument, std::to_string(expected) + " values (" +
           std::to_string(rows) + " rows of " + std::to_string(width) + ")",
           std::to_string(a.size()) + " values");
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "pa10ctl native core: control laws and simulation loop on Pinocchio";
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const Singular& e) {
      PyErr_SetString(PyExc_ArithmeticError, e.what());
    }
  });

  nb::class_<NativeModel>(m, "Model")
      .def("__init__",
           [](NativeModel* self, const std::vector<std::string>& kinds, const RowMat& axes,
              const std::vector<int>& parents, const RowMat& placements,
              const std::vector<std::string>& names, const RowMat& inertias,
              const std::vector<std::string>& frame_names, const std::vector<int>& frame_joints,
              const std::vector<int>& frame_parents, const std::vector<int>& frame_types,
              const RowMat& frame_placements, const RowMat& frame_inertias,
              const Vec& armature, const Vec6& gravity, const Vec& effort, const Vec& velocity,
              const Vec& lower, const Vec& upper) {
             new (self) NativeModel(model_from_rows(
                 kinds, axes, parents, placements, names, inertias, frame_names, frame_joints,
                 frame_parents, frame_types, frame_placements, frame_inertias, armature,
                 gravity, effort, velocity, lower, upper));
           })
      .def("assign", [](NativeModel& self, NativeModel& fresh) { self.assign(fresh.model); },
           "fresh"_a,
           "Take the values of `fresh` (a model of the same structure, built from the rows of "
           "the changed Python model): every controller built on this model sees them.")
      .def_prop_ro("nq", [](const NativeModel& s) { return s.model.nq; })
      .def_prop_ro("nv", [](const NativeModel& s) { return s.model.nv; })
      .def_prop_ro("njoints", [](const NativeModel& s) { return s.model.njoints; })
      .def_prop_ro("nframes", [](const NativeModel& s) { return s.model.nframes; })
      .def_prop_ro("gravity", [](const NativeModel& s) { return Vec6(s.model.gravity.toVector()); })
      .def("rnea",
           [](const NativeModel& s, const Vec& q, const Vec& v, const Vec& a) {
             return dynamics_call(s, q, v, a, "a", "joint accelerations (nv)",
                                  [](auto&&... x) { return Vec(rnea(x...)); });
           })
      .def("aba",
           [](const NativeModel& s, const Vec& q, const Vec& v, const Vec& tau) {
             return dynamics_call(s, q, v, tau, "tau", "joint torques (nv)",
                                  [](auto&&... x) { return Vec(aba(x...)); });
           })
      .def("crba",
           [](const NativeModel& s, const Vec& q) {
             check_size("q", q.size(), s.model.nq, "joint values (nq)");
             Data d(s.model);
             return symmetric_from_upper(crba_upper(s.model, d, q));
           })
      .def("frame_placement", [](const NativeModel& s, const Vec& q, int frame) {
        check_size("q", q.size(), s.model.nq, "joint values (nq)");
        check_index("frame", frame, s.model.nframes);
        Data d(s.model);
        frames_forward_kinematics(s.model, d, q);
        Eigen::Matrix4d T = d.oMf[static_cast<pinocchio::FrameIndex>(frame)].toHomogeneousMatrix();
        return T;
      });

  m.def("time_law", [](int law, double t, double T) {
    check_law(law);
    return Eigen::Vector3d(time_law(static_cast<Law>(law), t, T));
  });

  nb::class_<JointReference>(m, "JointReference")
      .def(nb::new_(&make_joint_reference), "kind"_a, "q0"_a, "delta"_a, "duration"_a, "start"_a,
           "law"_a, "times"_a, "a0"_a, "a1"_a, "a2"_a, "a3"_a);
  nb::class_<CartesianLine>(m, "CartesianLine")
      .def(nb::new_(&make_line), "p0"_a, "delta"_a, "rotation"_a, "duration"_a, "start"_a,
           "law"_a);

  nb::class_<Controller>(m, "Controller")
      .def("reset",
           [](Controller& c, const Vec& q, const Vec& v) {
             check_state(c.model(), q, v);
             c.reset(q, v);
           })
      .def("compute",
           [](Controller& c, double t, nb::handle q, nb::handle v, nb::handle wrench,
              nb::handle out) {
             const auto qa = step_array<StepIn>(q, "q", c.nq, false);
             const auto va = step_array<StepIn>(v, "v", c.nv, false);
             const auto ha = step_array<StepIn>(wrench, "wrench", 6, false);
             auto oa = step_array<StepOut>(out, "out", c.nv, true);
             const Vec qq = Eigen::Map<const Vec>(qa.data(), c.nq);
             const Vec vv = Eigen::Map<const Vec>(va.data(), c.nv);
             const Vec6 h = Eigen::Map<const Vec6>(ha.data());
             Vec tau(c.nv);
             c.compute(t, qq, vv, h, tau);
             Eigen::Map<Vec>(oa.data(), c.nv) = tau;
           },
           "t"_a, "q"_a.none(), "v"_a.none(), "wrench"_a.none(), "out"_a.none())
      .def_prop_ro("nq", [](const Controller& c) { return c.nq; })
      .def_prop_ro("nv", [](const Controller& c) { return c.nv; })
      .def_prop_ro("monitor", [](Controller& c) -> Vec& { return c.monitor; },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("reference_position", [](Controller& c) -> Vec3& { return c.reference_position; },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("reference_velocity", [](Controller& c) -> Vec3& { return c.reference_velocity; },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("reference_q", [](Controller& c) -> Vec& { return c.reference_q; },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("reference_v", [](Controller& c) -> Vec& { return c.reference_v; },
                   nb::rv_policy::reference_internal);

  m.def("time_step",
        [](Controller& c, double t, const Vec& q, const Vec& v, const Vec6& h, int n) {
          check_state(c.model(), q, v);
          Vec tau(c.nv);
          return time_us(n, [&] { c.compute(t, q, v, h, tau); });
        },
        "controller"_a, "t"_a, "q"_a, "v"_a, "h"_a, "n"_a,
        "Mean time of one native step [us], n steps back to back (no Python in between).");
  m.def("time_floor",
        [](Controller& c, const Vec& q, const Vec& v, int n) {
          check_state(c.model(), q, v);
          return time_us(n, [&] { c.pinocchio_calls(q, v); });
        },
        "controller"_a, "q"_a, "v"_a, "n"_a,
        "Mean time of the Pinocchio calls of one step alone [us] (the step's floor).");
  m.def("time_rnea", [](const NativeModel& s, const Vec& q, const Vec& v, const Vec& a, int n) {
    return dynamics_call(s, q, v, a, "a", "joint accelerations (nv)", [n](auto&&... x) {
      return time_us(n, [&] { rnea(x...); });
    });
  });
  m.def("time_aba", [](const NativeModel& s, const Vec& q, const Vec& v, const Vec& tau, int n) {
    return dynamics_call(s, q, v, tau, "tau", "joint torques (nv)", [n](auto&&... x) {
      return time_us(n, [&] { aba(x...); });
    });
  });

  nb::class_<JointInverseDynamics, Controller>(m, "JointInverseDynamics")
      .def(nb::init<ModelPtr, JointReference, const Mat&, const Mat&>());
  nb::class_<PDGravity, Controller>(m, "PDGravity")
      .def(nb::init<ModelPtr, JointReference, const Mat&, const Mat&>());
  nb::class_<SlotineLi, Controller>(m, "SlotineLi")
      .def(nb::init<ModelPtr, JointReference, const Mat&, const Mat&>());

  // the task-space arguments shared by the three laws, in this order:
  // robot, n_monitor, line, orientation, damping, damping_threshold, has_posture, posture,
  // posture_kp, posture_kd, sigma_every, sigma_watch, frame
  nb::class_<TaskSpaceController, Controller>(m, "TaskSpaceController")
      .def_prop_ro("e", [](TaskSpaceController& c) -> Vec6& { return c.e; },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("de", [](TaskSpaceController& c) -> Vec6& { return c.de; },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("posture", [](TaskSpaceController& c) { return c.posture; });
  nb::class_<OperationalSpace, TaskSpaceController>(m, "OperationalSpace")
      .def("__init__", [](OperationalSpace* self, const Mat& kp, const Mat& kd, ModelPtr r,
                          CartesianLine line, int orient, double damping, double threshold,
                          bool has_posture, const Vec& posture, const Mat& pkp, const Mat& pkd,
                          int sigma_every, double sigma_watch, int frame) {
        new (self) OperationalSpace(kp, kd, r, 3, line, orient, damping, threshold, has_posture,
                                    posture, pkp, pkd, sigma_every, sigma_watch, frame);
      });
  nb::class_<Impedance, TaskSpaceController>(m, "Impedance")
      .def("__init__", [](Impedance* self, const Mat& md, const Mat& kd, const Mat& kp, bool fm,
                          ModelPtr r, CartesianLine line, int orient, double damping,
                          double threshold, bool has_posture, const Vec& posture, const Mat& pkp,
                          const Mat& pkd, int sigma_every, double sigma_watch, int frame) {
        new (self) Impedance(md, kd, kp, fm, r, 3, line, orient, damping, threshold, has_posture,
                             posture, pkp, pkd, sigma_every, sigma_watch, frame);
      });
  nb::class_<Admittance, TaskSpaceController>(m, "Admittance")
      .def("__init__",
           [](Admittance* self, const Mat& ma, double d_high, double d_low, double speed_scale,
              const Mat& ka, const Mat& kpi, const Mat& kdi, bool compensate, ModelPtr r,
              CartesianLine line, int orient, double damping, double threshold, bool has_posture,
              const Vec& posture, const Mat& pkp, const Mat& pkd, int sigma_every,
              double sigma_watch, int frame) {
             new (self) Admittance(ma, d_high, d_low, speed_scale, ka, kpi, kdi, compensate, r, 4,
                                   line, orient, damping, threshold, has_posture, posture, pkp,
                                   pkd, sigma_every, sigma_watch, frame);
           })
      .def_prop_ro("x_c", [](Admittance& c) -> Vec3& { return c.x_c; },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("xd_c", [](Admittance& c) -> Vec3& { return c.xd_c; },
                   nb::rv_policy::reference_internal);

  nb::class_<Environment>(m, "Environment")
      .def_static("prescribed",
                  [](const Vec6& full, double t_start, double t_full) {
                    return make_environment(Environment::Prescribed, [&](Environment& e) {
                      e.full = full; e.t_start = t_start; e.t_full = t_full;
                    });
                  })
      .def_static("wall",
                  [](const Vec3& point, const Vec3& normal, double stiffness, double damping) {
                    return make_environment(Environment::Wall, [&](Environment& e) {
                      e.point = point; e.normal = normal; e.stiffness = stiffness;
                      e.damping = damping;
                    });
                  })
      .def_static("human",
                  [](CartesianLine goal, double stiffness, double damping) {
                    return make_environment(Environment::Human, [&](Environment& e) {
                      e.goal = goal; e.stiffness = stiffness; e.damping = damping;
                    });
                  })
      .def("wrench", [](Environment& e, double t, const Vec3& p, const Vec3& pdot) {
        Vec6 h;
        e.wrench(t, p, pdot, h);
        return h;
      });

  nb::class_<RunResult>(m, "RunResult")
      .def_ro("status", &RunResult::status)
      .def_ro("step", &RunResult::step)
      .def_ro("joint", &RunResult::joint)
      .def_ro("rows", &RunResult::rows)
      .def_ro("time", &RunResult::time)
      .def_ro("kinetic_energy", &RunResult::kinetic_energy)
      .def_ro("message", &RunResult::message)
      .def_ro("wrench_measured", &RunResult::wrench_measured);

  m.def("run",
        [](const NativeModel& robot, Controller* controller, EnvironmentPtr environment,
           int frame, const Vec& q0, const Vec& v0, int n_ctrl, int sub, double dt,
           double control_dt, bool rk4, bool has_sensor, const RowMat& noise, bool has_filter,
           double filter_a, bool saturate, const Vec& limits, double max_kinetic_energy,
           Out<double> t, Out<double> q, Out<double> v, Out<double> q_des, Out<double> v_des,
           Out<double> tau, Out<double> tau_command, Out<double> tool_position,
           Out<double> tool_position_des, Out<double> tool_velocity,
           Out<double> tool_velocity_des, Out<double> tool_rotation, Out<double> wrench,
           Out<double> wrench_measured, Out<double> energy, Out<double> monitor,
           Out<bool> saturated, nb::object progress, int check_every) {
          const Model& md = robot.model;
          const int nq = md.nq, nv = md.nv;
          if (controller != nullptr && (controller->nq != nq || controller->nv != nv))
            refuse("controller", "a controller of a robot with nq = " + std::to_string(nq) +
                   ", nv = " + std::to_string(nv), "nq = " + std::to_string(controller->nq) +
                   ", nv = " + std::to_string(controller->nv));
          check_index("frame", frame, md.nframes);
          check_state(md, q0, v0);
          if (n_ctrl < 0) refuse("n_ctrl", "a number of control steps >= 0", std::to_string(n_ctrl));
          if (sub < 1) refuse("sub", "integration steps per control step >= 1", std::to_string(sub));
          const int rows = n_ctrl + 1;
          if (has_sensor) check_shape("noise", noise, rows, 6);
          if (saturate) check_size("limits", limits.size(), nv, "torque limits (nv)");
          const int n_monitor = controller ? static_cast<int>(controller->monitor.size()) : 0;
          check_log("t", t, rows, 1);
          check_log("q", q, rows, nq);
          check_log("v", v, rows, nv);
          check_log("q_des", q_des, rows, nq);
          check_log("v_des", v_des, rows, nv);
          check_log("tau", tau, rows, nv);
          check_log("tau_command", tau_command, rows, nv);
          check_log("tool_position", tool_position, rows, 3);
          check_log("tool_position_des", tool_position_des, rows, 3);
          check_log("tool_velocity", tool_velocity, rows, 3);
          check_log("tool_velocity_des", tool_velocity_des, rows, 3);
          check_log("tool_rotation", tool_rotation, rows, 9);
          check_log("wrench", wrench, rows, 6);
          check_log("wrench_measured", wrench_measured, rows, 6);
          check_log("energy", energy, rows, 1);
          if (controller != nullptr) check_log("monitor", monitor, rows, n_monitor);
          check_log("saturated", saturated, rows, nv);
          Log log{t, q, v, q_des, v_des, tau, tau_command, tool_position, tool_position_des,
                  tool_velocity, tool_velocity_des, tool_rotation, wrench, wrench_measured,
                  energy, monitor, saturated};
          return run(robot, controller, environment, frame, q0, v0, n_ctrl, sub, dt,
                     control_dt, rk4, has_sensor, noise, has_filter, filter_a, saturate, limits,
                     max_kinetic_energy, log, progress, check_every);
        },
        "robot"_a, "controller"_a.none(), "environment"_a.none(), "frame"_a, "q0"_a, "v0"_a,
        "n_ctrl"_a, "sub"_a, "dt"_a, "control_dt"_a, "rk4"_a, "has_sensor"_a, "noise"_a,
        "has_filter"_a, "filter_a"_a, "saturate"_a, "limits"_a, "max_kinetic_energy"_a, "t"_a,
        "q"_a, "v"_a, "q_des"_a, "v_des"_a, "tau"_a, "tau_command"_a, "tool_position"_a,
        "tool_position_des"_a, "tool_velocity"_a, "tool_velocity_des"_a, "tool_rotation"_a,
        "wrench"_a, "wrench_measured"_a, "energy"_a, "monitor"_a, "saturated"_a,
        "progress"_a.none(), "check_every"_a);
}
