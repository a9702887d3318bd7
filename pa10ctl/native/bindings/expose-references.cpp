// pa10ctl native core, bindings: the references (time_law, JointReference, CartesianLine), built
// from the arrays of pa10ctl.trajectory once they are checked.

#include <string>

#include "common.hpp"
#include "pa10ctl/references.hpp"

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

}  // namespace

void pa10ctl::expose_references(nb::module_& m) {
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
}
