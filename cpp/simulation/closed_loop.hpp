// The servo loop of multicontact.experiment.Experiment.run in C++: per control cycle k
//   q, qd <- MuJoCo (logged; a robot on a free joint: converted once here to the controller's
//            Pinocchio free-flyer coordinates, freeJointToPinocchio in plant.hpp)
//   sensing.read(k)                          (sensors, noise, geometry, ground truth)
//   every contact's estimated point / normal -> the controller
//   motion-task references, when they change  (sampled up front by the Python side)
//   the tangential friction compensation on: f_tangential of the contacts on extraction sensors
//            -> the controller
//   Controller::update(q, qd, f_measured, f_desired[k]) -> tau (logged with everything else)
//   divergence check: tau, q and qd finite
//   plant.step(tau)                          (delay, ZOH, mj_step2 + mj_step..., mj_forward)
//   divergence check: MuJoCo has not reset the state (its bad qpos / qvel / qacc warning
//   counters have not risen)
// Life cycles (setLifecycleSchedule): for a contact under the controller's life cycle the loop
// calls approach() / release() at scheduled cycles, before that cycle's update; everything else
// (the re-approach of a held loss, reapproach_speed; the posture's return after a release,
// return_time) is the controller's life cycle, as on a robot. contact_phase logs each contact's
// phase after the update, f_desired_applied the force its controller was handed, torque_scaling
// the torque limits' factors (contact, task, posture).
// Faults (setFaults, faults.hpp): encoder noise / quantisation on the q, q_dot the controller
// sees (logged as q_input / qd_input; q / qd stay MuJoCo's), servo jitter (the period's physics
// steps vary, t_servo logs the instant), and per fault whether it is active (fault_active).
// The log arrays are the caller's (row-major float64, n_steps rows, handed over by name with
// setLog); the task references likewise.  run(k0, k1) runs cycles k0..k1-1 and allocates
// nothing (every buffer is sized at construction / set-up), so the Python side can run it in
// chunks with the GIL released and print progress in between.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "contact_geometry.hpp"
#include "multicontact/controller.hpp"
#include "plant.hpp"
#include "sensing.hpp"

namespace multicontact {
class Aob;
}

namespace multicontact::simulation {

class ClosedLoop {
 public:
  /// Why run() stopped: done, a non-finite state / torque (before the cycle's step), or
  /// MuJoCo found a bad number in qpos / qvel / qacc during the cycle's step and reset the state.
  enum class Reason { Ok = 0, NonFinite = 1, BadQpos = 2, BadQvel = 3, BadQacc = 4 };
  struct Outcome {
    long k = 0;                ///< cycles completed (Ok: k1); else the cycle that diverged
    Reason reason = Reason::Ok;
  };

  /// `contacts`: the sensing's contacts by the controller's contact names (each a point
  /// contact, in the controller's order).  Throws std::invalid_argument on a mismatch.
  ClosedLoop(Controller& controller, Plant& plant, Sensing& sensing, const std::vector<std::string>& contacts,
             long n_steps);

  /// The names setLog accepts, and the columns each needs per row (q: the controller's nq, qd:
  /// its nv, tau: the actuated joints na; contacts m, tasks K).  A fixed base: nq = nv = na.
  long steps() const { return n_; }
  static const std::vector<std::string>& logNames();
  int logColumns(const std::string& name) const;
  /// A log array: `rows` x `cols` row-major doubles, kept by the caller while the loop lives.
  /// f_desired is read, the others written.  Throws on an unknown name or a wrong shape.
  void setLog(const std::string& name, double* data, long rows, long cols);

  /// Motion tasks (the controller's, by name).  Joint / point: references X, XD, XA
  /// (n_steps x rows, row-major) set when `changed[k]`; task_actual gets q[qpos_index] / the
  /// point's position along the axes.  Orientation: task_actual = R_d vee(skew part of
  /// R_d^T R) (reference fixed).  `log_row`: the task's first column in task_actual.
  void addJointTask(const std::string& name, int log_row, int qpos_index, const double* X, const double* XD,
                    const double* XA, const bool* changed);
  void addPointTask(const std::string& name, int log_row, int body, const Vec3& point,
                    const std::vector<Vec3>& axes, const double* X, const double* XD, const double* XA,
                    const bool* changed);
  void addOrientationTask(int log_row, int body, const Mat9& R_d);
  /// Centre-of-mass task (the controller's, by name): references as a point task's;
  /// task_actual = the axes . MuJoCo's centre of mass of the subtree of `body` (the robot's root).
  void addComTask(const std::string& name, int log_row, int body, const std::vector<Vec3>& axes, const double* X,
                  const double* XD, const double* XA, const bool* changed);
  /// A support (the controller's, by name) to log, in the order of the support_* columns: the
  /// controller's predicted normal force, friction ratio and centre of pressure, and from MuJoCo
  /// the support frame's origin (`point` in `body`'s frame) and z axis (`R_link`: the support
  /// frame in the link frame, row-major) in world, and the true wrench the robot applies at the
  /// support point, in the support frame (f, m; MuJoCo's contact forces of the robot geom
  /// `geom` with any other geom).  Before setLog (one column group per support added).
  void addSupport(const std::string& name, int body, int geom, const Vec3& point, const Mat9& R_link);
  int supportsLogged() const { return static_cast<int>(supports_.size()); }

  /// Faults, before setLog: encoder faults; `jitter`: per cycle the servo instant's offset in
  /// physics steps (n_steps values, the first 0; empty: none), every period keeping >= 1 physics
  /// step; `windows`: per scenario fault its cycles [k0, k1) (the fault_active columns).
  void setFaults(std::vector<EncoderFault> encoders, std::vector<int> jitter,
                 const std::vector<std::pair<long, long>>& windows);

  /// A managed contact's schedule (the controller's contact `name`, under setContactLifecycle):
  /// approach() at `speed` [m/s] in cycle `k_approach` (< 0: never), release() in cycle
  /// `k_release` (< 0: never). Throws std::invalid_argument on an unknown / unmanaged contact, a
  /// second schedule for it or a speed the controller would refuse.
  void setLifecycleSchedule(const std::string& name, long k_approach, double speed, long k_release);

  /// Cycles k0 .. k1 - 1 (0 <= k0 <= k1 <= n_steps; every log set).  Stops at the first
  /// divergence.  Throws std::invalid_argument on bad arguments (before any cycle), and lets a
  /// controller set-up error (a non-finite task reference) and a MuJoCo error (MujocoError)
  /// through.
  Outcome run(long k0, long k1);

 private:
  struct Log {
    double* data = nullptr;
    long cols = 0;
    double* row(long k) const { return data + k * cols; }
  };
  enum class TaskKind { Joint, Point, Orientation, Com };
  struct Task {
    TaskKind kind = TaskKind::Joint;
    int index = -1;  // controller task index
    int log_row = 0, rows = 0;
    int qpos = -1, body = -1;
    Vec3 point{};
    std::vector<Vec3> axes;
    Mat9 R_d{};
    const double *X = nullptr, *XD = nullptr, *XA = nullptr;
    const bool* changed = nullptr;
    Eigen::VectorXd x, xd, xdd;  // reference buffers, sized once
  };
  struct SupportLog {
    int index = -1;  // controller support index
    int body = -1, geom = -1;
    Vec3 point{};
    Mat9 R{};
  };
  std::vector<SupportLog> supports_;
  struct Schedule {
    std::string name;  // the controller's contact (approach / release take the name)
    int index = -1;
    long k_approach = -1, k_release = -1;
    double speed = 0.0;
  };
  std::vector<Schedule> schedules_;
  Log* logByName(const std::string& name);
  bool cycle(long k, Outcome& out);

  Controller& ctrl_;
  Plant& plant_;
  Sensing& sensing_;
  long n_;
  int nq_, nv_, na_, m_, K_;
  bool floating_;
  std::vector<int> contact_index_;
  std::vector<const Aob*> aob_;  // per contact: its row's AOB (logs R, active state), or null
  std::vector<Task> tasks_;
  int bad0_[3];  // MuJoCo's bad qpos / qvel / qacc warning counts at construction
  Log q_, qd_, tau_, f_desired_, f_measured_, f_true_, f_hat_, R_, active_state_, contact_point_, normal_,
      contact_point_link_, surface_pos_, slip_speed_, sensing_variance_, ncontacts_, status_, task_actual_,
      task_error_, support_normal_force_, support_friction_, support_cop_, support_pos_, support_z_,
      support_wrench_true_, com_;
  int com_body_ = -1;  // the robot's root body (MuJoCo), for the com log
  std::vector<EncoderFault> encoders_;
  std::vector<int> jitter_;
  std::vector<std::pair<long, long>> windows_;
  Log q_input_, qd_input_, tau_applied_, t_servo_, fault_active_, f_measured_clean_, f_tangential_,
      f_tangential_true_, contact_phase_, f_desired_applied_, torque_scaling_, design_stiffness_;
};

/// Controller::update alone on logged inputs (n rows of q, qd: nq; f_measured, f_desired:
/// the controller's contact rows; row-major), for the benchmark's breakdown.
void replayUpdates(Controller& controller, const double* q, const double* qd, const double* f_measured,
                   const double* f_desired, long n);

}  // namespace multicontact::simulation
