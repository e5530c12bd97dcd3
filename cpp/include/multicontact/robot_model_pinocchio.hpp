// Access to the Pinocchio objects behind RobotModel / RobotData, for C++ users who want
// to run Pinocchio algorithms themselves. Including this pulls in Pinocchio's headers.
#pragma once

#include <pinocchio/multibody.hpp>

#include "multicontact/robot_model.hpp"

namespace multicontact {

struct PinocchioModel {
  pinocchio::Model model;
};

struct PinocchioData {
  explicit PinocchioData(const pinocchio::Model& m) : data(m) {}
  pinocchio::Data data;
};

}  // namespace multicontact
