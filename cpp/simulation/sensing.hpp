// What the controller measures every servo cycle, and the ground truth beside it: the one
// sensing path of the simulation (python/multicontact/simulation/sensing.py sets it up from the
// scene and draws the noise; its docstring states the model).  Per contact i, read(k) gives:
//   f_measured  the contact's sensor reading (with noise and surface roughness) projected on
//               the estimated normal [N]
//   f_true      MuJoCo's contact force between the contact's robot geom and its object,
//               projected on the same normal [N]
//   f_tangential / f_tangential_true   the force across the normal (world), from the sensor's
//               wrench split by the geometry (a force/torque sensor with `extract`: its
//               contacts' normal readings come from the same split, friction_extraction.hpp)
//               and MuJoCo's
//   point_link, normal, point_world   the geometric estimate (ContactEstimator)
//   slip_speed  the tangential speed of the robot's material point relative to the object
//               body [m/s] (optionally low-passed), sensing_variance the model's variance [N^2]
//   ncontacts   MuJoCo contacts between the two geoms, surface_pos the object body's origin
// The scenario's reading faults (faults.hpp) corrupt f_measured last, after the physics.
// Sensors: a force/torque sensor (MuJoCo force sensor at a site, rotated to world, plus the
// weight of the subtree beyond it) or a load cell (k x + c x' of an object's slide joints).
//
// Everything is sized at construction: read() allocates nothing (and throws only a MuJoCo
// error, see mujoco_errors.hpp).
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <string>
#include <vector>

#include "contact_geometry.hpp"
#include "faults.hpp"

namespace multicontact::simulation {

/// The set-up of a Sensing, filled by the Python side.
struct SensingSpec {
  struct LoadCellJoint {
    int qpos_adr = 0, dof_adr = 0;
    double stiffness = 0.0, damping = 0.0;
    Vec3 axis{};  ///< world unit axis
  };
  struct Sensor {
    bool load_cell = false;
    int site = -1, force_adr = -1;   ///< force/torque: site id, sensordata address of its force sensor
    Vec3 weight{};                   ///< force/torque: subtree mass x gravity (compensated)
    std::vector<LoadCellJoint> joints;  ///< load cell
    std::vector<double> noise;       ///< n_steps x 3 per-component noise [N], or empty
    /// force/torque: split the wrench into the contacts' forces (friction_extraction.hpp)
    /// instead of projecting the force on each normal; needs the site's torque sensor
    bool extract = false;
    int torque_adr = -1;                ///< sensordata address of its torque sensor
    int weight_body = -1;               ///< the body whose subtree's weight is compensated (its COM)
    std::vector<double> torque_noise;   ///< n_steps x 3 per-component moment noise [N m], or empty
  };
  struct Contact {
    ContactEstimator estimator;
    int link_body = -1, object_body = -1;  ///< MuJoCo body ids
    int robot_geom = -1, object_geom = -1; ///< MuJoCo geom ids (ground truth)
    int sensor = -1;                       ///< index into sensors
    double base_variance = 0.0;            ///< sensor noise variance the model reports [N^2]
    double sliding_variance = 0.0, sliding_speed_ref = 1.0, sliding_speed_filter = 0.0;
  };
  double h = 0.002;            ///< servo period [s] (slip speed)
  long n_steps = 0;            ///< rows of the noise arrays
  std::vector<Sensor> sensors;
  std::vector<Contact> contacts;
  std::vector<double> roughness_z;  ///< n_steps x ncontacts standard normal draws, or empty (no roughness)
  std::vector<ReadingFault> faults;    ///< applied to f_measured after the physics, in this order
  std::vector<SurfaceMotion> surfaces; ///< moved mount anchors: a load cell on one reads k (x - d) + c (x' - d')
};

class Sensing {
 public:
  /// Throws std::invalid_argument on an inconsistent spec (ids, sizes).
  Sensing(const mjModel* m, const mjData* d, SensingSpec spec);

  /// Sensors, geometry and ground truth at servo cycle k (0 <= k < n_steps; the data must be
  /// forwarded).
  void read(long k);
  /// Contact i's geometric estimate at the current state (no other effect).
  void geometry(int i, ContactEstimate& out) const noexcept;

  const mjData* data() const { return d_; }
  int contacts() const { return nc_; }
  long steps() const { return spec_.n_steps; }
  /// Whether read(k) is defined: 0 <= k < n_steps, or any k without per-cycle noise draws.
  bool covers(long k) const { return !draws_ || (0 <= k && k < spec_.n_steps); }
  // per-contact outputs of the last read(): nc values, or nc x 3 row-major
  double* fMeasured() { return f_measured_.data(); }
  /// f_measured before the reading faults (= f_measured without faults)
  double* fClean() { return f_clean_.data(); }
  double* fTrue() { return f_true_.data(); }
  double* pointLink() { return point_link_.data(); }
  double* normal() { return normal_.data(); }
  double* pointWorld() { return point_world_.data(); }
  double* surfacePos() { return surface_pos_.data(); }
  double* slipSpeed() { return slip_speed_.data(); }
  double* sensingVariance() { return variance_.data(); }
  std::int64_t* nContacts() { return ncontacts_.data(); }
  /// per contact (nc x 3, world): the tangential force the sensor's wrench gives (extraction
  /// sensors; NaN for the others) and MuJoCo's (ground truth), across the estimated normal
  double* fTangential() { return f_tangential_.data(); }
  /// Whether contact i's sensor splits its wrench (extraction): fTangential is measured for it.
  bool extracts(int i) const { return spec_.sensors[spec_.contacts[i].sensor].extract; }
  double* fTangentialTrue() { return f_tangential_true_.data(); }

 private:
  struct PairEntry { int g1, g2, contact; double sign; };

  const mjModel* m_;
  const mjData* d_;
  SensingSpec spec_;
  int nc_;
  bool elliptic_;
  bool draws_ = false;                // any per-cycle noise arrays
  std::vector<PairEntry> pairs_;      // (geom1, geom2) -> contact, sign
  // per cycle scratch
  std::vector<Vec3> f_sensor_, f_true_world_, m_sensor_;
  std::vector<std::vector<int>> sensor_contacts_;  // extraction sensors: their contacts
  std::vector<ContactEstimate> geo_;
  // slip: the previous cycle's (point_link, point_world, object origin), filtered velocity
  std::vector<Vec3> prev_pl_, prev_pw_, prev_pe_, vfilt_;
  std::vector<char> have_prev_;
  // outputs
  std::vector<double> prev_fm_;       // the previous cycle's f_measured (frozen readings)
  std::vector<double> f_clean_;
  std::vector<double> f_measured_, f_true_, point_link_, normal_, point_world_, surface_pos_, slip_speed_,
      variance_, f_tangential_, f_tangential_true_;
  std::vector<std::int64_t> ncontacts_;
};

}  // namespace multicontact::simulation
