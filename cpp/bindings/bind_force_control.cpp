// Python bindings of the per-contact force controllers (multicontact._core).
//
// Every controller is held by std::shared_ptr, so the same object can be handed to the
// C++ multi-contact controller (one std::shared_ptr<ForceController> per contact row) and
// inspected from Python.
//
// update(y, f_desired, v_normal=0.0) -> u (float); the per-cycle outcome is the `status`
// property (ForceStatus.Ok or ForceStatus.MeasurementRejected) of the controller and its
// sensor_faults() bits (SENSOR_FAULT_FLAGS; multicontact.force_control.SensorFault).
// Set-up errors raise ValueError (std::invalid_argument). `params` returns a copy: a
// controller's parameters change only through its validating setters.
#include <nanobind/nanobind.h>
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/optional.h>

#include <cmath>
#include <limits>
#include <memory>

#include "multicontact/force_control/aob.hpp"
#include "multicontact/force_control/discrete_plant.hpp"
#include "multicontact/force_control/force_controller.hpp"
#include "multicontact/force_control/pi_force.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using multicontact::Aob;
using multicontact::AobParams;
using multicontact::ForceController;
using multicontact::ForceStatus;
using multicontact::PiForceController;
using multicontact::PiForceParams;
using multicontact::StiffnessEstimatorParams;

namespace {

template <class C>
double py_update(C& c, double y, double f_desired, double v_normal) {
  double u = 0.0;
  c.update(y, f_desired, v_normal, u);
  return u;
}

}  // namespace

void bind_force_control(nb::module_& m) {
  nb::enum_<ForceStatus>(m, "ForceStatus", "Per-cycle outcome of a force controller.")
      .value("Ok", ForceStatus::Ok)
      .value("MeasurementRejected", ForceStatus::MeasurementRejected,
             "non-finite input: predicted without correcting, u kept finite");

  nb::class_<ForceController>(m, "ForceController",
                              "One linear force controller per contact row (f_ddot = k_s u).")
      .def("reset", &ForceController::reset, "f_measured"_a,
           "Restart (force control of the contact switched on); f_measured initialises the "
           "force estimate.")
      .def(
          "update",
          [](ForceController& c, double y, double f_desired, double v_normal) {
            return py_update(c, y, f_desired, v_normal);
          },
          "y"_a, "f_desired"_a, "v_normal"_a = 0.0,
          "One servo step: measured force y [N], desired force [N], velocity along the row "
          "[m/s]. Returns the commanded acceleration u = f_c* [m/s^2].")
      .def(
          "update_with_status",
          [](ForceController& c, double y, double f_desired, double v_normal) {
            double u = 0.0;
            ForceStatus s = c.update(y, f_desired, v_normal, u);
            return std::make_pair(u, s);
          },
          "y"_a, "f_desired"_a, "v_normal"_a = 0.0, "Like update() but returns (u, status).")
      .def("force_estimate", &ForceController::forceEstimate,
           "Force estimate f_c_hat for eq. 11 [N].")
      .def("set_applied_command", &ForceController::setAppliedCommand, "u_applied"_a,
           "Anti-windup: the command really applied this cycle (s u, 0 <= s <= 1) after the "
           "torque limits; call after update().")
      .def("sensor_faults", &ForceController::sensorFaults,
           "SensorFault bits of the last update (0: plausible).")
      .def("command_limited", &ForceController::commandLimited,
           "True when the last update limited its own command (velocity bound).");

  m.attr("SENSOR_FAULT_FLAGS") = nb::make_tuple(
      nb::make_tuple("DROPOUT", static_cast<std::uint32_t>(multicontact::kSensorDropout)),
      nb::make_tuple("INNOVATION", static_cast<std::uint32_t>(multicontact::kSensorInnovation)),
      nb::make_tuple("STUCK", static_cast<std::uint32_t>(multicontact::kSensorStuck)),
      nb::make_tuple("RECOVERING", static_cast<std::uint32_t>(multicontact::kSensorRecovering)));

  // --- AOB -------------------------------------------------------------------------------
  nb::class_<StiffnessEstimatorParams>(m, "StiffnessEstimatorParams",
                                       "On-line stiffness estimation of the AOB (aob.md section 10).")
      .def(
          "__init__",
          [](StiffnessEstimatorParams* p, bool enabled, double k_min, double k_max, double time_constant,
             double v_min, double redesign_fraction, double significance, double f_min, double consistency) {
            new (p) StiffnessEstimatorParams{enabled, k_min, k_max, time_constant, v_min, redesign_fraction,
                                             significance, f_min, consistency};
          },
          "enabled"_a = false, "k_min"_a = StiffnessEstimatorParams().k_min,
          "k_max"_a = StiffnessEstimatorParams().k_max,
          "time_constant"_a = StiffnessEstimatorParams().time_constant,
          "v_min"_a = StiffnessEstimatorParams().v_min,
          "redesign_fraction"_a = StiffnessEstimatorParams().redesign_fraction,
          "significance"_a = StiffnessEstimatorParams().significance,
          "f_min"_a = StiffnessEstimatorParams().f_min, "consistency"_a = StiffnessEstimatorParams().consistency)
      .def_rw("enabled", &StiffnessEstimatorParams::enabled, "estimate k_s and re-design on line")
      .def_rw("k_min", &StiffnessEstimatorParams::k_min, "lower bound [N/m] (NaN: ks / 5)")
      .def_rw("k_max", &StiffnessEstimatorParams::k_max, "upper bound [N/m] (NaN: 5 ks)")
      .def_rw("f_min", &StiffnessEstimatorParams::f_min,
              "least force estimate for a reading to be used [N] (NaN: 3 sqrt(R); -inf: all)")
      .def_rw("consistency", &StiffnessEstimatorParams::consistency,
              "largest mean normalised residual before the AOB falls back to its nominal model (inf: off)")
      .def_rw("time_constant", &StiffnessEstimatorParams::time_constant, "forgetting while moving [s]")
      .def_rw("v_min", &StiffnessEstimatorParams::v_min, "excitation gate on |v_normal| [m/s]")
      .def_rw("redesign_fraction", &StiffnessEstimatorParams::redesign_fraction,
              "re-design when the estimate is off the model by more than this fraction")
      .def_rw("significance", &StiffnessEstimatorParams::significance,
              "re-design only when the estimate is off the model by more than this many standard deviations");

  nb::class_<AobParams>(m, "AobParams",
                        "Parameters of the active observer (see aob.hpp). A controller's "
                        "`params` is a copy: change them with its setters.")
      .def(
          "__init__",
          [](AobParams* p, double h, double ks, double Td, const Eigen::VectorXd& L, double Lc,
             const Eigen::Vector4d& Q, int window, double R_floor, double R_init, bool fixed_R,
             bool variance_from_readings,
             double gate, double gate_floor, int gate_accept, int stuck_samples,
             double max_abs_reading, double v_max, double v_time, const StiffnessEstimatorParams& stiffness,
             double q_p_edge, double edge_time, double edge_min, double velocity_variance) {
            new (p) AobParams();
            p->h = h;
            p->ks = ks;
            p->Td = Td;
            p->L = L;
            p->Lc = Lc;
            p->Q = Q;
            p->window = window;
            p->R_floor = R_floor;
            p->R_init = R_init;
            p->fixed_R = fixed_R;
            p->variance_from_readings = variance_from_readings;
            p->gate = gate;
            p->gate_floor = gate_floor;
            p->gate_accept = gate_accept;
            p->stuck_samples = stuck_samples;
            p->max_abs_reading = max_abs_reading;
            p->v_max = v_max;
            p->v_time = v_time;
            p->stiffness = stiffness;
            p->q_p_edge = q_p_edge;
            p->edge_time = edge_time;
            p->edge_min = edge_min;
            p->velocity_variance = velocity_variance;
          },
          "h"_a = AobParams().h, "ks"_a = AobParams().ks, "Td"_a = AobParams().Td, "L"_a = AobParams().L,
          "Lc"_a = AobParams().Lc, "Q"_a = AobParams().Q, "window"_a = AobParams().window,
          "R_floor"_a = AobParams().R_floor, "R_init"_a = AobParams().R_init, "fixed_R"_a = AobParams().fixed_R,
          "variance_from_readings"_a = AobParams().variance_from_readings, "gate"_a = AobParams().gate,
          "gate_floor"_a = AobParams().gate_floor, "gate_accept"_a = AobParams().gate_accept,
          "stuck_samples"_a = AobParams().stuck_samples,
          "max_abs_reading"_a = AobParams().max_abs_reading, "v_max"_a = AobParams().v_max,
          "v_time"_a = AobParams().v_time, "stiffness"_a = StiffnessEstimatorParams(),
          "q_p_edge"_a = AobParams().q_p_edge, "edge_time"_a = AobParams().edge_time,
          "edge_min"_a = AobParams().edge_min, "velocity_variance"_a = AobParams().velocity_variance)
      .def_rw("h", &AobParams::h, "servo period [s]")
      .def_rw("ks", &AobParams::ks, "model stiffness [N/m]")
      .def_rw("Td", &AobParams::Td, "input delay [s], 0 <= Td <= h")
      .def_rw("L", &AobParams::L, "state feedback (3 with delay state, 2 for Td = 0)")
      .def_rw("Lc", &AobParams::Lc, "reference gain (NaN: computed from L)")
      .def_rw("Q", &AobParams::Q, "Q diagonal [q_f, q_fdot, q_u, q_p] (q_u unused if Td = 0)")
      .def_rw("window", &AobParams::window, "variance window N [samples]")
      .def_rw("R_floor", &AobParams::R_floor, "lower bound on R [N^2]")
      .def_rw("R_init", &AobParams::R_init, "R until the window is full / fixed R [N^2]")
      .def_rw("fixed_R", &AobParams::fixed_R, "R = R_init always")
      .def_rw("variance_from_readings", &AobParams::variance_from_readings,
              "the paper's R: sample variance of the window's readings (else second differences)")
      .def_rw("gate", &AobParams::gate, "innovation gate on nu^2 / S (inf: off)")
      .def_rw("gate_floor", &AobParams::gate_floor, "lower bound on the gate's R [N^2]")
      .def_rw("gate_accept", &AobParams::gate_accept,
              "the reading that makes this many gate rejections in a row is used (a real change)")
      .def_rw("stuck_samples", &AobParams::stuck_samples,
              "bit-identical readings in a row that are stuck (0: off)")
      .def_rw("max_abs_reading", &AobParams::max_abs_reading, "|y| beyond this is a dropout [N]")
      .def_rw("v_max", &AobParams::v_max, "normal-velocity bound [m/s] (inf: off)")
      .def_rw("v_time", &AobParams::v_time, "time constant of the velocity bound [s], >= h")
      .def_rw("stiffness", &AobParams::stiffness, "on-line stiffness estimation (StiffnessEstimatorParams)")
      .def_rw("q_p_edge", &AobParams::q_p_edge, "active-state weight right after a command edge (NaN: off)")
      .def_rw("edge_time", &AobParams::edge_time, "decay time constant of the raised q_p [s]")
      .def_rw("edge_min", &AobParams::edge_min, "command change in one cycle that raises q_p in full [N] (NaN: 3 sqrt(R_init)); smaller in proportion")
      .def_rw("velocity_variance", &AobParams::velocity_variance,
              "variance of the normal velocity as a measurement of f_dot / k_s [(m/s)^2] (NaN: off)")
      .def_rw("velocity_stiffness", &AobParams::velocity_stiffness,
              "the velocity measurement's k_v from the on-line stiffness estimate (no re-design)")
      .def_rw("velocity_stiffness_time", &AobParams::velocity_stiffness_time,
              "low-pass time constant of k_v over the estimator's updated cycles [s]")
      .def_rw("velocity_stiffness_confidence", &AobParams::velocity_stiffness_confidence,
              "largest relative standard deviation of the estimate that moves k_v")
      .def_rw("velocity_stiffness_range", &AobParams::velocity_stiffness_range,
              "bounds of k_v as fractions of the nominal k_s");

  nb::class_<Aob, ForceController>(
      m, "Aob",
      "Active observer force controller: Kalman observer with an active state (input "
      "disturbance), time-varying gain, R from a windowed sample variance. With Q[3] = "
      "q_p = 0 it is plain state feedback with a Kalman observer.")
      .def(nb::init<const AobParams&>(), "params"_a)
      .def("set_state", &Aob::setState, "xhat"_a, "u_prev"_a = 0.0,
           "Set the observer state (size dim) and the previous command; P -> Q.")
      .def_prop_ro("params", [](const Aob& a) { return a.params(); },
                   "a copy of the parameters (the model's: set_noise / set_model_stiffness change them; after an "
                   "on-line re-design the design in use is model_stiffness, L, Lc)")
      .def("set_noise", &Aob::setNoise, "R_init"_a, "fixed_R"_a,
           "R_init [N^2] (> 0) and fixed_R, validated.")
      .def("set_model_stiffness", &Aob::setModelStiffness, "ks"_a,
           "New model stiffness [N/m]; L1, L2, Lc re-scaled so that the closed-loop poles stay.")
      .def_prop_ro("recovering", &Aob::recovering, "corrections clipped after a dropout")
      .def_prop_ro("model_stiffness", &Aob::modelStiffness, "k_s of the design in use [N/m]")
      .def_prop_ro("stiffness_estimate", &Aob::stiffnessEstimate,
                   "on-line stiffness estimate [N/m] (NaN when estimation is off)")
      .def_prop_ro("stiffness_stddev", &Aob::stiffnessStddev,
                   "standard deviation of the stiffness estimate [N/m] (NaN when off)")
      .def_prop_ro("velocity_stiffness", &Aob::velocityStiffness,
                   "k_v of the velocity measurement v = f_dot / k_v [N/m]")
      .def_prop_ro("nominal_stiffness", &Aob::nominalStiffness,
                   "the nominal k_s (constructor / set_model_stiffness): the stiffness estimate's fallback")
      .def_prop_ro("stiffness_residual", [](const Aob& a) { return a.stiffnessEstimator().nis; },
                   "mean normalised residual of the stiffness regression (1: the data fit the spring)")
      .def_prop_ro("stiffness_updates", [](const Aob& a) { return a.stiffnessEstimator().updates; },
                   "regression updates of the stiffness estimate since the last reset (moving contact)")
      .def_prop_ro(
          "counts",
          [](const Aob& a) {
            const multicontact::AobCounts& c = a.counts();
            nb::dict d;
            d["dropout"] = c.dropout;
            d["rejected"] = c.rejected;
            d["accepted"] = c.accepted;
            d["stuck"] = c.stuck;
            d["recovering"] = c.recovering;
            d["velocity_limited"] = c.velocity_limited;
            d["redesigned"] = c.redesigned;
            d["fallbacks"] = c.fallbacks;
            return d;
          },
          "plausibility findings since the last reset (dict of counts)")
      .def_prop_ro("dim", &Aob::dim, "observer state dimension (4 with delay state, else 3)")
      .def_prop_ro("has_delay_state", &Aob::hasDelayState)
      .def_prop_ro("force", &Aob::forceEstimate, "estimated force [N]")
      .def_prop_ro("force_rate", &Aob::forceRate, "estimated force rate [N/s]")
      .def_prop_ro("delayed_input", &Aob::delayedInput, "estimated u_{k-1} (0 if Td = 0)")
      .def_prop_ro("active_state", &Aob::activeState, "phat, input disturbance [units of u]")
      .def_prop_ro("phat", &Aob::activeState, "alias of active_state")
      .def_prop_ro("R", &Aob::R, "measurement variance used in the last step [N^2]")
      .def_prop_ro("last_u", &Aob::lastU)
      .def_prop_ro("last_reference", &Aob::lastReference, "r_k = Lc f_desired")
      .def_prop_ro("status", &Aob::status)
      .def_prop_ro("Lc", &Aob::Lc)
      .def_prop_ro("active_weight", &Aob::activeWeight, "the active-state weight q_p in use (raised after a command edge)")
      .def_prop_ro("window_count", &Aob::windowCount, "samples in the variance window")
      .def_prop_ro("xhat", &Aob::xhat)
      .def_prop_ro("K", &Aob::K, "Kalman gain of the last step")
      .def_prop_ro("P", &Aob::P, "a-posteriori covariance")
      .def_prop_ro("L", &Aob::L)
      .def_prop_ro("Lr", &Aob::Lr, "[L, 1]")
      .def_prop_ro("Phi_r", &Aob::PhiR)
      .def_prop_ro("Gam_r", &Aob::GamR)
      .def_prop_ro("Phi_n", &Aob::PhiN, "Phi_r - Gam_r L_r");

  m.def(
      "aob_discretize",
      [](double h, double ks, double Td) {
        Eigen::MatrixXd Phi;
        Eigen::VectorXd Gam;
        multicontact::aobDiscretize(h, ks, Td, Phi, Gam);
        return std::make_pair(Phi, Gam);
      },
      "h"_a, "ks"_a, "Td"_a,
      "(Phi_d, Gam_d) of f_ddot = ks u with input delay Td (3 states if Td > 0, else 2).");
  m.def("aob_reference_gain", &multicontact::aobReferenceGain, "Phi_d"_a, "Gam_d"_a, "L"_a,
        "Lc = [C (I - Phi_d + Gam_d L)^-1 Gam_d]^-1.");
  m.attr("AOB_SETTLING_2PCT") = multicontact::kAobSettling2Pct;
  m.attr("AOB_MIN_SETTLING_SAMPLES") = multicontact::kAobMinSettlingSamples;
  m.def("aob_closed_form_gains", &multicontact::aobClosedFormGains, "wn"_a, "ks"_a, "h"_a,
        "L = [L1, L2, L3] for Td = h, double pole exp(-wn h), delay pole 0 (aob.md section 4).");
  m.def("aob_design", &multicontact::aobDesign, "settling_time"_a, "ks"_a, "h"_a,
        "AobParams from the closed form of aob.md section 4 (Td = h, critically damped pair, "
        "delay pole at 0); the C++ side of multicontact.force_control.design_aob.");

  // --- PI ----------------------------------------------------------------------------------
  nb::class_<PiForceParams>(m, "PiForceParams")
      .def(
          "__init__",
          [](PiForceParams* p, double kp, double ki, double kv, double h, int stuck_samples,
             double max_abs_reading) {
            new (p) PiForceParams{kp, ki, kv, h, stuck_samples, max_abs_reading};
          },
          "kp"_a = PiForceParams().kp, "ki"_a = PiForceParams().ki, "kv"_a = PiForceParams().kv,
          "h"_a = PiForceParams().h,
          "stuck_samples"_a = PiForceParams().stuck_samples,
          "max_abs_reading"_a = PiForceParams().max_abs_reading)
      .def_rw("kp", &PiForceParams::kp)
      .def_rw("ki", &PiForceParams::ki)
      .def_rw("kv", &PiForceParams::kv)
      .def_rw("h", &PiForceParams::h)
      .def_rw("stuck_samples", &PiForceParams::stuck_samples)
      .def_rw("max_abs_reading", &PiForceParams::max_abs_reading);

  nb::class_<PiForceController, ForceController>(
      m, "PiForceController",
      "PI force control with velocity damping: u = kp e + ki int(e) - kv v_n.")
      .def(nb::init<const PiForceParams&>(), "params"_a)
      .def(
          "__init__",
          [](PiForceController* c, double kp, double ki, double kv, double h) {
            new (c) PiForceController(PiForceParams{kp, ki, kv, h});
          },
          "kp"_a, "ki"_a, "kv"_a, "h"_a)
      .def_prop_ro("params", [](const PiForceController& c) { return c.params(); },
                   "a copy of the parameters in use (set_gains changes the gains)")
      .def("set_gains", &PiForceController::setGains, "kp"_a, "ki"_a, "kv"_a,
           "New gains (validated); the integral is kept.")
      .def_prop_ro("integral", &PiForceController::integral, "int(e) [N s]")
      .def_prop_ro("error", &PiForceController::error, "last valid e = f_d - y [N]")
      .def_prop_ro("last_u", &PiForceController::lastU)
      .def_prop_ro("status", &PiForceController::status);

  // --- test bench -------------------------------------------------------------------------
  m.def(
      "simulate_discrete_plant",
      [](ForceController& c, double ks_true, double h, double Td, const Eigen::VectorXd& f_desired,
         std::optional<Eigen::VectorXd> noise, std::optional<Eigen::VectorXd> hold,
         std::optional<Eigen::VectorXd> applied, std::optional<Eigen::VectorXd> u_limit,
         std::optional<Eigen::VectorXd> force_jump, std::optional<Eigen::VectorXd> stiffness,
         std::optional<Eigen::VectorXd> v_noise, bool report_applied, double disturbance, double f0) {
        multicontact::DiscretePlantInput in;
        in.f_desired = f_desired;
        if (noise) in.noise = *noise;
        if (hold) in.hold = *hold;
        if (applied) in.applied = *applied;
        if (u_limit) in.u_limit = *u_limit;
        if (force_jump) in.force_jump = *force_jump;
        if (stiffness) in.stiffness = *stiffness;
        if (v_noise) in.v_noise = *v_noise;
        in.report_applied = report_applied;
        in.disturbance = disturbance;
        in.f0 = f0;
        multicontact::DiscretePlantRun r = multicontact::simulateDiscretePlant(c, ks_true, h, Td, in);
        nb::dict d;
        d["f"] = r.f;
        d["y"] = r.y;
        d["u"] = r.u;
        d["u_applied"] = r.u_applied;
        d["f_hat"] = r.f_hat;
        d["v"] = r.v;
        d["faults"] = r.faults;
        d["limited"] = r.limited;
        return d;
      },
      "controller"_a, "ks_true"_a, "h"_a, "Td"_a, "f_desired"_a, "noise"_a = nb::none(),
      "hold"_a = nb::none(), "applied"_a = nb::none(), "u_limit"_a = nb::none(), "force_jump"_a = nb::none(),
      "stiffness"_a = nb::none(), "v_noise"_a = nb::none(), "report_applied"_a = true, "disturbance"_a = 0.0, "f0"_a = 0.0,
      "Closed loop of a force controller with the discrete plant f_ddot = ks_true u (input "
      "delay Td), per-sample reading noise (NaN: dropout), frozen readings (hold != 0), "
      "applied fraction of u or a limit on |u| (setAppliedCommand when < 1 and report_applied), true force "
      "jumps, a true stiffness per sample (force and velocity continuous), noise on the normal velocity. Returns a dict of arrays: f, y, u, u_applied, f_hat, v, faults, limited.");
}
