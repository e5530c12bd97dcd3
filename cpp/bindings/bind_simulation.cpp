// Python bindings of the simulation loop (cpp/simulation/, MuJoCo's C API): the contact
// estimators, the plant's servo step, the sensing and the closed loop, as
// multicontact._core.simulation.  MuJoCo objects come in as the Python mujoco.MjModel /
// MjData (their raw mjModel* / mjData* via `_address`), kept alive by the objects using them.
// Arguments are checked here; the work is in cpp/simulation/.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <cstdint>
#include <string>
#include <tuple>

#include "closed_loop.hpp"
#include "contact_geometry.hpp"
#include "faults.hpp"
#include "mujoco_errors.hpp"
#include "multicontact/controller.hpp"
#include "plant.hpp"
#include "sensing.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace multicontact;
using namespace multicontact::simulation;

namespace {

using CArray1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using CArray2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using BoolArray = nb::ndarray<const bool, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

const mjModel* modelOf(nb::handle m) {
  return reinterpret_cast<const mjModel*>(nb::cast<std::uintptr_t>(m.attr("_address")));
}
mjData* dataOf(nb::handle d) { return reinterpret_cast<mjData*>(nb::cast<std::uintptr_t>(d.attr("_address"))); }

nb::tuple tuple3(const Vec3& v) { return nb::make_tuple(v[0], v[1], v[2]); }

nb::tuple estimateTuple(const ContactEstimate& e) {
  return nb::make_tuple(tuple3(e.point_link), tuple3(e.normal), tuple3(e.point_world));
}

// a numpy view of n values (cols = 0) or n x cols values; the binding's reference_internal
// policy ties it to the object that owns the memory
template <class T>
nb::ndarray<nb::numpy, T> view(T* data, size_t n, size_t cols = 0) {
  if (cols == 0) return nb::ndarray<nb::numpy, T>(data, {n}, nb::handle());
  return nb::ndarray<nb::numpy, T>(data, {n, cols}, nb::handle());
}

std::vector<double> noiseRows(const nb::object& a, long n_steps, size_t cols, const char* what) {
  if (a.is_none()) return {};
  auto arr = nb::cast<CArray2>(a);
  if (arr.shape(0) != static_cast<size_t>(n_steps) || arr.shape(1) != cols)
    throw nb::value_error((std::string(what) + " must be a C-contiguous float64 array of shape (n_steps, " +
                           std::to_string(cols) + ")").c_str());
  return std::vector<double>(arr.data(), arr.data() + arr.size());
}

void checkRefs(long n_steps, int rows, const CArray2& X, const CArray2& XD,
               const CArray2& XA, const BoolArray& changed) {
  for (const CArray2* a : {&X, &XD, &XA})
    if (a->shape(0) < static_cast<size_t>(n_steps) || a->shape(1) != static_cast<size_t>(rows))
      throw nb::value_error("task references must be (n_steps, task rows) float64 arrays");
  if (changed.shape(0) < static_cast<size_t>(n_steps)) throw nb::value_error("changed must have n_steps entries");
}

using SurfaceTuple = std::tuple<int, int, double, double, double, double, double, double, int>;
SurfaceMotion surfaceOf(const SurfaceTuple& t) {
  SurfaceMotion s;
  std::tie(s.qpos_adr, s.dof_adr, s.stiffness, s.damping, s.t_start, s.t_end, s.amplitude, s.ramp, s.profile) = t;
  if (s.profile < SurfaceMotion::Step || s.profile > SurfaceMotion::Smooth)
    throw nb::value_error("unknown surface profile");
  return s;
}
constexpr const char* kSurfaceDoc =
    "(qpos adr, dof adr, stiffness, damping, t_start, t_end, amplitude, ramp, profile 0 step / 1 ramp / 2 smooth)";

const char* pairName(ContactEstimator::Pair p) {
  switch (p) {
    case ContactEstimator::Pair::SpherePlane: return "sphere-plane";
    case ContactEstimator::Pair::SphereBox: return "sphere-box";
    case ContactEstimator::Pair::SphereCapsule: return "sphere-capsule";
    case ContactEstimator::Pair::CapsulePlane: return "capsule-plane";
    case ContactEstimator::Pair::CapsuleBox: return "capsule-box";
    case ContactEstimator::Pair::CapsuleCapsule: return "capsule-capsule";
    case ContactEstimator::Pair::BoxPlane: return "box-plane";
  }
  return "?";
}

}  // namespace

void bind_simulation(nb::module_& root) {
  nb::module_ m = root.def_submodule(
      "simulation", "The MuJoCo closed loop in C++ (contact estimators, plant step, sensing, servo loop)");

  // a MuJoCo error in a call from here raises mujoco.FatalError, as the mujoco module's own calls
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const MujocoError& e) {
      nb::object fatal = nb::module_::import_("mujoco").attr("FatalError");
      PyErr_SetString(fatal.ptr(), e.what());
    }
  });
  m.attr("MUJOCO_VERSION_HEADER") = mjVERSION_HEADER;
  m.def("mujoco_version", [] { return mj_version(); }, "mj_version() of the MuJoCo library this module is linked to");

  nb::class_<Primitive>(m, "Primitive", "A primitive shape for the contact estimators (plain data).")
      .def_static("sphere", &Primitive::sphere, "centre"_a, "radius"_a)
      .def_static("capsule", &Primitive::capsule, "p0"_a, "p1"_a, "radius"_a)
      .def_static("box", &Primitive::box, "centre"_a, "rotation"_a, "half_sizes"_a,
                  "rotation: 9 row-major entries (the box axes as columns)")
      .def_static("plane", &Primitive::plane, "point"_a, "normal"_a, "normal: unit, from the robot into the object");

  nb::class_<ContactEstimator>(m, "ContactEstimator",
                               "Servo-rate contact point / normal of a robot primitive (link frame) against an "
                               "object primitive (world, nominal pose).")
      .def(nb::init<const Primitive&, const Primitive&, double>(), "robot"_a, "object"_a, "tol"_a)
      .def("__call__",
           [](const ContactEstimator& e, const Vec3& p, const Mat9& R) {
             ContactEstimate out;
             e.estimate(p.data(), R.data(), out);
             return estimateTuple(out);
           },
           "p"_a, "R"_a,
           "(point_link, normal, point_world) as float 3-tuples; p: link origin in world, R: the 9 row-major "
           "entries of the link rotation.")
      .def_prop_ro("pair", [](const ContactEstimator& e) { return pairName(e.pair()); });

  nb::class_<SensingSpec>(m, "SensingSpec", "The set-up of a Sensing (sensors, contacts, noise draws).")
      .def(nb::init<>())
      .def_rw("h", &SensingSpec::h)
      .def_rw("n_steps", &SensingSpec::n_steps)
      .def("add_force_torque",
           [](SensingSpec& s, int site, int force_adr, const Vec3& weight, nb::object noise) {
             SensingSpec::Sensor x;
             x.site = site, x.force_adr = force_adr, x.weight = weight;
             x.noise = noiseRows(noise, s.n_steps, 3, "noise");
             s.sensors.push_back(std::move(x));
             return static_cast<int>(s.sensors.size()) - 1;
           },
           "site"_a, "force_adr"_a, "weight"_a, "noise"_a = nb::none(),
           "A force/torque sensor: MuJoCo site id, sensordata address of its force sensor, the compensated "
           "weight (subtree mass x gravity), per-cycle noise (n_steps, 3) or None. Returns its index.")
      .def("set_extraction",
           [](SensingSpec& s, int sensor, int torque_adr, int weight_body, nb::object torque_noise) {
             if (sensor < 0 || sensor >= static_cast<int>(s.sensors.size()) || s.sensors[sensor].load_cell)
               throw std::invalid_argument("set_extraction: sensor " + std::to_string(sensor) +
                                           " is not a force/torque sensor");
             auto& x = s.sensors[sensor];
             x.extract = true, x.torque_adr = torque_adr, x.weight_body = weight_body;
             x.torque_noise = noiseRows(torque_noise, s.n_steps, 3, "torque_noise");
           },
           "sensor"_a, "torque_adr"_a, "weight_body"_a, "torque_noise"_a = nb::none(),
           "Split this force/torque sensor's wrench into its contacts' forces (friction_extraction.hpp): "
           "sensordata address of its torque sensor, the body whose subtree weight is compensated, per-cycle "
           "moment noise (n_steps, 3) or None.")
      .def("add_load_cell",
           [](SensingSpec& s, const std::vector<std::tuple<int, int, double, double, Vec3>>& joints, nb::object noise) {
             SensingSpec::Sensor x;
             x.load_cell = true;
             for (const auto& [qa, da, k, c, ax] : joints) x.joints.push_back({qa, da, k, c, ax});
             x.noise = noiseRows(noise, s.n_steps, 3, "noise");
             s.sensors.push_back(std::move(x));
             return static_cast<int>(s.sensors.size()) - 1;
           },
           "joints"_a, "noise"_a = nb::none(),
           "A load cell: its object's slide joints [(qpos adr, dof adr, stiffness, damping, world axis)].")
      .def("add_contact",
           [](SensingSpec& s, const ContactEstimator& est, int link_body, int object_body, int robot_geom,
              int object_geom, int sensor, double base_variance, double sliding_variance, double sliding_speed_ref,
              double sliding_speed_filter) {
             s.contacts.push_back({est, link_body, object_body, robot_geom, object_geom, sensor, base_variance,
                                   sliding_variance, sliding_speed_ref, sliding_speed_filter});
           },
           "estimator"_a, "link_body"_a, "object_body"_a, "robot_geom"_a, "object_geom"_a, "sensor"_a,
           "base_variance"_a, "sliding_variance"_a, "sliding_speed_ref"_a, "sliding_speed_filter"_a)
      .def("set_roughness",
           [](SensingSpec& s, nb::object z) {
             s.roughness_z = noiseRows(z, s.n_steps, s.contacts.size(), "roughness draws");
           },
           "z"_a, "Standard normal draws (n_steps, ncontacts) of the roughness model, or None (off).")
      .def("add_reading_fault",
           [](SensingSpec& s, int kind, long k0, long k1, const std::vector<int>& contacts, double value,
              const std::vector<double>& draws) {
             ReadingFault f;
             f.kind = kind, f.k0 = k0, f.k1 = k1, f.contacts = contacts, f.value = value, f.draws = draws;
             s.faults.push_back(std::move(f));
           },
           "kind"_a, "k0"_a, "k1"_a, "contacts"_a, "value"_a = 0.0, "draws"_a = std::vector<double>(),
           "A reading fault (faults.hpp): kind 0 noise (value = std, draws (k1 - k0) x sensors x 3), 1 dropout, "
           "2 frozen, 3 zero, 4 bias (value added), 5 spike (value), on cycles [k0, k1).")
      .def("add_surface_motion",
           [](SensingSpec& s, const SurfaceTuple& t) { s.surfaces.push_back(surfaceOf(t)); }, "surface"_a,
           kSurfaceDoc);

  nb::class_<Sensing>(m, "Sensing", "The one sensing path (see cpp/simulation/sensing.hpp).")
      .def(
          "__init__",
          [](Sensing* s, nb::handle model, nb::handle data, const SensingSpec& spec) {
            new (s) Sensing(modelOf(model), dataOf(data), spec);
          },
          "model"_a, "data"_a, "spec"_a, nb::keep_alive<1, 2>(), nb::keep_alive<1, 3>())
      .def(
          "read",
          [](Sensing& s, long k) {
            if (!s.covers(k))
              throw nb::index_error(("cycle " + std::to_string(k) + " outside the noise drawn for " +
                                     std::to_string(s.steps()) + " cycles").c_str());
            s.read(k);
          },
          "k"_a)
      .def(
          "geometry",
          [](const Sensing& s, int i) {
            if (i < 0 || i >= s.contacts()) throw nb::index_error("contact index out of range");
            ContactEstimate e;
            s.geometry(i, e);
            return estimateTuple(e);
          },
          "i"_a)
      .def_prop_ro("f_measured", [](Sensing& s) { return view(s.fMeasured(), s.contacts()); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("f_measured_clean", [](Sensing& s) { return view(s.fClean(), s.contacts()); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("f_true", [](Sensing& s) { return view(s.fTrue(), s.contacts()); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("f_tangential", [](Sensing& s) { return view(s.fTangential(), s.contacts(), 3); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("f_tangential_true", [](Sensing& s) { return view(s.fTangentialTrue(), s.contacts(), 3); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("point_link", [](Sensing& s) { return view(s.pointLink(), s.contacts(), 3); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("normal", [](Sensing& s) { return view(s.normal(), s.contacts(), 3); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("point_world", [](Sensing& s) { return view(s.pointWorld(), s.contacts(), 3); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("surface_pos", [](Sensing& s) { return view(s.surfacePos(), s.contacts(), 3); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("slip_speed", [](Sensing& s) { return view(s.slipSpeed(), s.contacts()); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("sensing_variance", [](Sensing& s) { return view(s.sensingVariance(), s.contacts()); },
                   nb::rv_policy::reference_internal)
      .def_prop_ro("ncontacts", [](Sensing& s) { return view(s.nContacts(), s.contacts()); },
                   nb::rv_policy::reference_internal);

  nb::class_<Plant>(m, "Plant", "The plant's servo step (see cpp/simulation/plant.hpp).")
      .def(
          "__init__",
          [](Plant* p, nb::handle model, nb::handle data, int nq, int substeps, int delay_steps, int dof0) {
            new (p) Plant(modelOf(model), dataOf(data), nq, substeps, delay_steps, dof0);
          },
          "model"_a, "data"_a, "nq"_a, "substeps"_a, "delay_steps"_a, "dof0"_a = 0, nb::keep_alive<1, 2>(),
          nb::keep_alive<1, 3>())
      .def(
          "reset",
          [](Plant& p, const CArray1& tau0) {
            if (tau0.shape(0) != static_cast<size_t>(p.nq())) throw nb::value_error("tau0 must have nq values");
            p.reset(tau0.data());
          },
          "tau0"_a)
      .def(
          "step",
          [](Plant& p, const CArray1& tau, int substeps) {
            if (tau.shape(0) != static_cast<size_t>(p.nq())) throw nb::value_error("tau must have nq values");
            nb::gil_scoped_release release;
            p.step(tau.data(), substeps);
          },
          "tau"_a, "substeps"_a = -1)
      .def(
          "set_faults",
          [](Plant& p, const std::vector<SurfaceTuple>& surfaces,
             const std::vector<std::tuple<double, double, std::vector<double>>>& limits) {
            std::vector<SurfaceMotion> ss;
            for (const auto& t : surfaces) ss.push_back(surfaceOf(t));
            std::vector<TorqueLimit> ls;
            for (const auto& [t0, t1, lim] : limits) {
              for (double x : lim)
                if (!(x > 0.0)) throw nb::value_error("torque limits must be > 0");
              ls.push_back({t0, t1, lim});
            }
            p.setFaults(std::move(ss), std::move(ls));
          },
          "surfaces"_a, "limits"_a,
          (std::string("Surface motions ") + kSurfaceDoc + " and torque limits (t_start, t_end, per-joint limit).")
              .c_str())
      .def("forward", &Plant::forward)
      .def_prop_ro("forwarded", &Plant::forwarded)
      .def_prop_ro("dof0", &Plant::dof0)
      .def_prop_ro("step_count", &Plant::stepCount)
      .def_prop_ro("applied_tau", [](const Plant& p) {
        return std::vector<double>(p.appliedTau(), p.appliedTau() + p.nq());
      })
      .def_prop_ro("pending", [](const Plant& p) {
        std::vector<double> out(static_cast<size_t>(p.delaySteps()) * p.nq());
        p.pending(out.data());
        return out;
      }, "the queued torques, oldest first, flattened (delay_steps x nq)")
      .def_prop_rw("rne_post_constraint", &Plant::rnePostConstraint, &Plant::setRnePostConstraint);

  m.def(
      "free_joint_to_pinocchio",
      [](const CArray1& qpos, const CArray1& qvel) {
        const long n = static_cast<long>(qpos.shape(0)) - 7;
        if (n < 0 || static_cast<long>(qvel.shape(0)) != n + 6)
          throw nb::value_error("qpos must have 7 + n values and qvel 6 + n (a free joint, then n joints)");
        std::vector<double> q(n + 7), v(n + 6);
        freeJointToPinocchio(qpos.data(), qvel.data(), static_cast<int>(n), q.data(), v.data());
        return std::make_tuple(q, v);
      },
      "qpos"_a, "qvel"_a,
      "MuJoCo (qpos [p, qw qx qy qz, joints], qvel [v world, omega body, rates]) -> Pinocchio's free "
      "flyer (q [p, qx qy qz qw, joints], v [v body, omega body, rates]) (see cpp/simulation/plant.hpp).");
  m.def(
      "pinocchio_to_free_joint",
      [](const CArray1& q, const CArray1& v) {
        const long n = static_cast<long>(q.shape(0)) - 7;
        if (n < 0 || static_cast<long>(v.shape(0)) != n + 6)
          throw nb::value_error("q must have 7 + n values and v 6 + n (a free flyer, then n joints)");
        std::vector<double> qpos(n + 7), qvel(n + 6);
        pinocchioToFreeJoint(q.data(), v.data(), static_cast<int>(n), qpos.data(), qvel.data());
        return std::make_tuple(qpos, qvel);
      },
      "q"_a, "v"_a, "The inverse of free_joint_to_pinocchio.");

  nb::class_<ClosedLoop>(m, "ClosedLoop", "The servo loop of Experiment.run (see cpp/simulation/closed_loop.hpp).")
      .def(nb::init<Controller&, Plant&, Sensing&, const std::vector<std::string>&, long>(), "controller"_a,
           "plant"_a, "sensing"_a, "contacts"_a, "n_steps"_a, nb::keep_alive<1, 2>(), nb::keep_alive<1, 3>(),
           nb::keep_alive<1, 4>())
      .def_prop_ro_static("log_names", [](nb::handle) { return ClosedLoop::logNames(); })
      .def(
          "set_log",
          [](ClosedLoop& l, const std::string& name, nb::ndarray<double, nb::c_contig, nb::device::cpu> a) {
            const long rows = a.ndim() >= 1 ? static_cast<long>(a.shape(0)) : 0;
            const long cols = rows > 0 ? static_cast<long>(a.size()) / rows : l.logColumns(name);
            l.setLog(name, a.data(), rows, cols);
          },
          "name"_a, "array"_a.noconvert(), nb::keep_alive<1, 3>(),
          "A preallocated C-contiguous float64 log array (n_steps rows), written (f_desired: read) in place.")
      .def(
          "add_joint_task",
          [](ClosedLoop& l, const std::string& name, int log_row, int qpos_index, const CArray2& X,
             const CArray2& XD, const CArray2& XA, const BoolArray& changed) {
            checkRefs(l.steps(), 1, X, XD, XA, changed);
            l.addJointTask(name, log_row, qpos_index, X.data(), XD.data(), XA.data(), changed.data());
          },
          "name"_a, "log_row"_a, "qpos_index"_a, "X"_a.noconvert(), "XD"_a.noconvert(), "XA"_a.noconvert(),
          "changed"_a.noconvert(), nb::keep_alive<1, 5>(), nb::keep_alive<1, 6>(), nb::keep_alive<1, 7>(),
          nb::keep_alive<1, 8>())
      .def(
          "add_point_task",
          [](ClosedLoop& l, const std::string& name, int log_row, int body, const Vec3& point,
             const std::vector<Vec3>& axes, const CArray2& X, const CArray2& XD, const CArray2& XA,
             const BoolArray& changed) {
            checkRefs(l.steps(), static_cast<int>(axes.size()), X, XD, XA, changed);
            l.addPointTask(name, log_row, body, point, axes, X.data(), XD.data(), XA.data(), changed.data());
          },
          "name"_a, "log_row"_a, "body"_a, "point"_a, "axes"_a, "X"_a.noconvert(), "XD"_a.noconvert(),
          "XA"_a.noconvert(), "changed"_a.noconvert(), nb::keep_alive<1, 7>(), nb::keep_alive<1, 8>(),
          nb::keep_alive<1, 9>(), nb::keep_alive<1, 10>())
      .def("add_orientation_task", &ClosedLoop::addOrientationTask, "log_row"_a, "body"_a, "R_d"_a)
      .def(
          "add_com_task",
          [](ClosedLoop& l, const std::string& name, int log_row, int body, const std::vector<Vec3>& axes,
             const CArray2& X, const CArray2& XD, const CArray2& XA, const BoolArray& changed) {
            checkRefs(l.steps(), static_cast<int>(axes.size()), X, XD, XA, changed);
            l.addComTask(name, log_row, body, axes, X.data(), XD.data(), XA.data(), changed.data());
          },
          "name"_a, "log_row"_a, "body"_a, "axes"_a, "X"_a.noconvert(), "XD"_a.noconvert(), "XA"_a.noconvert(),
          "changed"_a.noconvert(), nb::keep_alive<1, 6>(), nb::keep_alive<1, 7>(), nb::keep_alive<1, 8>(),
          nb::keep_alive<1, 9>())
      .def("add_support", &ClosedLoop::addSupport, "name"_a, "body"_a, "geom"_a, "point"_a, "R_link"_a)
      .def(
          "set_faults",
          [](ClosedLoop& l,
             const std::vector<std::tuple<int, long, long, std::vector<int>, std::vector<int>, double, double, double,
                                          double, std::vector<double>>>& encoders,
             const std::vector<int>& jitter, const std::vector<std::pair<long, long>>& windows) {
            std::vector<EncoderFault> es;
            for (const auto& t : encoders) {
              EncoderFault e;
              std::tie(e.kind, e.k0, e.k1, e.q_index, e.v_index, e.std, e.velocity_std, e.resolution,
                       e.velocity_resolution, e.draws) = t;
              es.push_back(std::move(e));
            }
            l.setFaults(std::move(es), jitter, windows);
          },
          "encoders"_a, "jitter"_a, "windows"_a,
          "Before set_log: encoder faults [(kind 0 noise / 1 quantization, k0, k1, q indices, q_dot indices, std, "
          "velocity_std, resolution, velocity_resolution, draws (k1 - k0) x joints x 2)], the servo jitter (n_steps "
          "offsets in physics steps, or []) and every fault's cycles [(k0, k1)] (the fault_active columns).")
      .def("set_lifecycle_schedule", &ClosedLoop::setLifecycleSchedule, "contact"_a, "k_approach"_a, "speed"_a,
           "k_release"_a,
           "A managed contact's schedule: approach() at `speed` in cycle k_approach, release() in cycle k_release "
           "(< 0: never). The re-approach after a held loss and the posture's return after a release are the "
           "controller's life cycle (ContactLifecycle.reapproach_speed, return_time).")
      .def(
          "run",
          [](ClosedLoop& l, long k0, long k1) {
            ClosedLoop::Outcome o;
            {
              nb::gil_scoped_release release;
              o = l.run(k0, k1);
            }
            return std::make_tuple(o.k, static_cast<int>(o.reason));
          },
          "k0"_a, "k1"_a,
          "Cycles k0..k1-1 with the GIL released. Returns (k, reason): reason 0 = done (k = k1), 1 = the torque "
          "or the state of cycle k is not finite, 2 / 3 / 4 = MuJoCo found a bad qpos / qvel / qacc in cycle k's "
          "step (and reset the state).");

  // benchmark references (bench/bench_closed_loop.py)
  m.def(
      "replay_torques",
      [](nb::handle model, nb::handle data, int nq, int substeps, bool rne_post, const CArray2& applied) {
        if (applied.shape(1) != static_cast<size_t>(nq)) throw nb::value_error("applied must be (n, nq)");
        const mjModel* mm = modelOf(model);
        mjData* dd = dataOf(data);
        if (nq > mm->nv) throw nb::value_error("nq exceeds the model's nv");
        nb::gil_scoped_release release;
        replayTorques(mm, dd, nq, substeps, rne_post, applied.data(), static_cast<long>(applied.shape(0)));
      },
      "model"_a, "data"_a, "nq"_a, "substeps"_a, "rne_post_constraint"_a, "applied"_a.noconvert(),
      "MuJoCo alone: Plant.step's MuJoCo calls per row of applied torques (n, nq), in C++.");
  m.def(
      "replay_updates",
      [](Controller& c, const CArray2& q, const CArray2& qd, const CArray2& fm, const CArray2& fd) {
        const size_t n = q.shape(0), m = static_cast<size_t>(c.contactRows());
        if (q.shape(1) != static_cast<size_t>(c.robot().nq()) || qd.shape(1) != static_cast<size_t>(c.robot().nv()) ||
            fm.shape(1) != m || fd.shape(1) != m || qd.shape(0) != n || fm.shape(0) != n || fd.shape(0) != n)
          throw nb::value_error("q, qd (n, nq / nv) and f_measured, f_desired (n, contact rows) expected");
        nb::gil_scoped_release release;
        replayUpdates(c, q.data(), qd.data(), fm.data(), fd.data(), static_cast<long>(n));
      },
      "controller"_a, "q"_a.noconvert(), "qd"_a.noconvert(), "f_measured"_a.noconvert(), "f_desired"_a.noconvert(),
      "Controller.update alone on logged rows, in C++.");
}
