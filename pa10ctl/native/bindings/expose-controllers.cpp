// pa10ctl native core, bindings: the controllers. The base (Controller: reset, compute on NumPy
// arrays checked before a byte is read or written, the monitor and reference it logs), the
// joint-space laws and the task-space laws with their shared constructor arguments.

#include <cstddef>
#include <stdexcept>

#include "common.hpp"
#include "pa10ctl/controller.hpp"
#include "pa10ctl/joint_space.hpp"
#include "pa10ctl/task_space.hpp"
#include "pa10ctl/task_space_laws.hpp"

using namespace pa10ctl;

namespace {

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

}  // namespace

void pa10ctl::expose_controllers(nb::module_& m) {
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
}
