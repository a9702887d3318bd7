// pa10ctl native core, bindings: the native model (pa10ctl.native._core.Model), rebuilt from the
// rows of the Python model, and its dynamics calls (rnea, aba, crba, frame_placement).

#include <string>
#include <vector>

#include "common.hpp"
#include "pa10ctl/linalg.hpp"
#include "pa10ctl/model.hpp"
#include "pa10ctl/pinocchio_calls.hpp"

using namespace pa10ctl;

void pa10ctl::expose_model(nb::module_& m) {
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
}
