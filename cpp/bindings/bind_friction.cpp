// Python bindings of the joint friction compensation (joint_friction.hpp): the model as a
// value type (read-only after construction: a new model is made to change it) and the torque.
#include <nanobind/nanobind.h>
#include <nanobind/eigen/dense.h>

#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include "multicontact/friction_extraction.hpp"
#include "multicontact/joint_friction.hpp"
#include "multicontact/tangential_friction.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using multicontact::JointFrictionModel;
using multicontact::TangentialFrictionModel;
using multicontact::TangentialSource;

void bind_friction(nb::module_& m) {
  nb::class_<JointFrictionModel>(m, "JointFrictionModel",
                                 "Joint friction compensation: Coulomb + viscous per actuated joint, blended at rest "
                                 "towards the commanded acceleration's direction (joint_friction.hpp).")
      .def("__init__",
           [](JointFrictionModel* self, const Eigen::VectorXd& coulomb, const Eigen::VectorXd& viscous, double v_s,
              double a_s, double fraction, double edge_fraction, double edge_time, double edge_min, double h) {
             JointFrictionModel f;
             f.coulomb = coulomb, f.viscous = viscous, f.v_s = v_s, f.a_s = a_s, f.fraction = fraction;
             f.edge_fraction = edge_fraction, f.edge_time = edge_time, f.edge_min = edge_min, f.h = h;
             multicontact::validateJointFriction(f, static_cast<int>(coulomb.size()));
             new (self) JointFrictionModel(f);
           },
           "coulomb"_a, "viscous"_a, "v_s"_a = JointFrictionModel().v_s, "a_s"_a = JointFrictionModel().a_s,
           "fraction"_a = JointFrictionModel().fraction, "edge_fraction"_a = JointFrictionModel().edge_fraction,
           "edge_time"_a = JointFrictionModel().edge_time, "edge_min"_a = JointFrictionModel().edge_min,
           "h"_a = JointFrictionModel().h)
      .def_prop_ro("coulomb", [](const JointFrictionModel& f) { return f.coulomb; })
      .def_prop_ro("viscous", [](const JointFrictionModel& f) { return f.viscous; })
      .def_prop_ro("v_s", [](const JointFrictionModel& f) { return f.v_s; })
      .def_prop_ro("a_s", [](const JointFrictionModel& f) { return f.a_s; })
      .def_prop_ro("fraction", [](const JointFrictionModel& f) { return f.fraction; })
      .def_prop_ro("edge_fraction", [](const JointFrictionModel& f) { return f.edge_fraction; },
                   "s right after a force command's step (NaN: off), decaying to fraction with edge_time")
      .def_prop_ro("edge_time", [](const JointFrictionModel& f) { return f.edge_time; })
      .def_prop_ro("edge_min", [](const JointFrictionModel& f) { return f.edge_min; })
      .def_prop_ro("h", [](const JointFrictionModel& f) { return f.h; })
      .def("torque",
           [](const JointFrictionModel& f, const Eigen::VectorXd& qdot, const Eigen::VectorXd& qddot_cmd) {
             const Eigen::Index n = f.coulomb.size();
             if (qdot.size() != n || qddot_cmd.size() != n)
               throw std::invalid_argument("JointFrictionModel.torque: qdot and qddot_cmd need " + std::to_string(n) +
                                           " entries");
             Eigen::VectorXd out(n);
             multicontact::jointFrictionTorque(f, qdot, qddot_cmd, out);
             return out;
           },
           "qdot"_a, "qddot_cmd"_a, "the compensation torque for the actuated joints' velocities and commanded "
           "accelerations");

  nb::class_<TangentialFrictionModel>(m, "TangentialFrictionModel",
                                      "Tangential friction compensation J_p^T f_t per contact: f_t measured (the "
                                      "sensor's extraction) or mu_hat f_n along the slip (tangential_friction.hpp).")
      .def("__init__",
           [](TangentialFrictionModel* self, const std::string& source, double fraction, double max_force, double v_s,
              double alpha, double min_normal_force) {
             TangentialFrictionModel f;
             if (source == "measured")
               f.source = TangentialSource::Measured;
             else if (source == "model")
               f.source = TangentialSource::Model;
             else
               throw std::invalid_argument("tangential friction: source must be 'measured' or 'model', got '" + source +
                                           "'");
             f.fraction = fraction, f.max_force = max_force, f.v_s = v_s, f.alpha = alpha;
             f.min_normal_force = min_normal_force;
             multicontact::validateTangentialFriction(f);
             new (self) TangentialFrictionModel(f);
           },
           "source"_a = "measured", "fraction"_a = TangentialFrictionModel().fraction,
           "max_force"_a = TangentialFrictionModel().max_force, "v_s"_a = TangentialFrictionModel().v_s,
           "alpha"_a = TangentialFrictionModel().alpha,
           "min_normal_force"_a = TangentialFrictionModel().min_normal_force)
      .def_prop_ro("source", [](const TangentialFrictionModel& f) {
        return std::string(f.source == TangentialSource::Model ? "model" : "measured"); })
      .def_prop_ro("fraction", [](const TangentialFrictionModel& f) { return f.fraction; })
      .def_prop_ro("max_force", [](const TangentialFrictionModel& f) { return f.max_force; })
      .def_prop_ro("v_s", [](const TangentialFrictionModel& f) { return f.v_s; })
      .def_prop_ro("alpha", [](const TangentialFrictionModel& f) { return f.alpha; })
      .def_prop_ro("min_normal_force", [](const TangentialFrictionModel& f) { return f.min_normal_force; });

  m.attr("MAX_CONTACTS_PER_SENSOR") = multicontact::kMaxContactsPerSensor;
  m.def("extract_contact_forces",
        [](const Eigen::Vector3d& F, const Eigen::Vector3d& M, const Eigen::Vector3d& origin,
           const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& normals) {
          const Eigen::Index k = points.cols();
          if (k < 1 || k > multicontact::kMaxContactsPerSensor || normals.cols() != k)
            throw std::invalid_argument("extract_contact_forces: points and normals must be 3 x k with k in 1.." +
                                        std::to_string(multicontact::kMaxContactsPerSensor) + " (got " +
                                        std::to_string(k) + " and " + std::to_string(normals.cols()) + " columns)");
          Eigen::Matrix3Xd forces(3, k), tangential(3, k);
          Eigen::VectorXd normal(k);
          const double r = multicontact::extractContactForces(F, M, origin, points, normals, forces, normal, tangential);
          return nb::make_tuple(forces, normal, tangential, r);
        },
        "F"_a, "M"_a, "origin"_a, "points"_a, "normals"_a,
        "Per-contact forces from a sensor wrench (friction_extraction.hpp): (forces 3 x k, normal k, tangential "
        "3 x k, rms residual of the wrench equations).");
  nb::class_<multicontact::FrictionCoefficientEstimate>(m, "FrictionCoefficientEstimate",
                                                        "On-line friction coefficient of a sliding contact.")
      .def("__init__",
           [](multicontact::FrictionCoefficientEstimate* self, double alpha, double min_speed, double min_normal_force) {
             if (!(alpha > 0.0 && alpha <= 1.0)) throw std::invalid_argument("alpha must be in (0, 1]");
             if (!(min_speed >= 0.0)) throw std::invalid_argument("min_speed must be >= 0");
             if (!(min_normal_force > 0.0)) throw std::invalid_argument("min_normal_force must be > 0");
             new (self) multicontact::FrictionCoefficientEstimate{alpha, min_speed, min_normal_force};
           },
           "alpha"_a = multicontact::FrictionCoefficientEstimate().alpha,
           "min_speed"_a = multicontact::FrictionCoefficientEstimate().min_speed,
           "min_normal_force"_a = multicontact::FrictionCoefficientEstimate().min_normal_force)
      .def("update", &multicontact::FrictionCoefficientEstimate::update, "tangential_force"_a, "normal_force"_a,
           "tangential_speed"_a)
      .def_prop_ro("mu", [](const multicontact::FrictionCoefficientEstimate& e) { return e.mu; })
      .def_prop_ro("samples", [](const multicontact::FrictionCoefficientEstimate& e) { return e.samples; });
}
