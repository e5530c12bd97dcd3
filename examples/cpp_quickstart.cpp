// The C++ core on its own: the PUMA560 with two contacts on the tool (the paper's 4.1),
// an Active Observer per contact, orientation + wrist-x motion in the contact null space,
// one servo cycle. Built against the installed package by tests/test_cpp_core.py with the README's
// two CMake lines: find_package(multicontact) ... target_link_libraries(app PRIVATE multicontact::multicontact)
#include <cmath>
#include <cstdio>
#include <memory>

#include <multicontact/controller.hpp>
#include <multicontact/force_control/aob.hpp>

using namespace multicontact;

int main(int argc, char** argv) {
  // the robot files ship with the Python package (site-packages/multicontact/models) and in the
  // source tree (python/multicontact/models); `cmake --install` installs the library alone
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODELS_DIR (the folder with puma560.xml)\n", argv[0]);
    return 2;
  }
  const std::string models = argv[1];
  auto robot = RobotModel::fromFile(models + "/puma560.xml");
  Controller ctrl(robot);
  ctrl.addContact("table", ContactType::Point, "link6", Vector3d(0.10, 0, 0.165), Vector3d(0, 0, -1));
  ctrl.addContact("board", ContactType::Point, "link6", Vector3d(0, -0.135, 0.03), Vector3d(0, -1, 0));
  // one Active Observer per contact row, designed for the paper's 0.23 s at 500 Hz (aob.md)
  ctrl.setForceController("table", 0, std::make_shared<Aob>(aobDesign(0.23, 6000.0, 0.002)));
  ctrl.setForceController("board", 0, std::make_shared<Aob>(aobDesign(0.23, 6000.0, 0.002)));
  ctrl.addOrientationTask("tool", "link6", VectorXd::Constant(3, 100.0), VectorXd::Constant(3, 20.0));
  Matrix3Xd x_axis(3, 1);
  x_axis << 1, 0, 0;
  ctrl.addPointTask("wrist_x", "link6", Vector3d::Zero(), x_axis, VectorXd::Constant(1, 100.0),
                    VectorXd::Constant(1, 20.0));

  VectorXd q(6), qdot = VectorXd::Zero(6);
  q << 0.0, M_PI / 4, -M_PI, 0.0, -M_PI / 4, 0.0;
  VectorXd f_measured = VectorXd::Constant(2, 5.0), f_desired = VectorXd::Constant(2, 10.0);
  const std::uint32_t status = ctrl.update(q, qdot, f_measured, f_desired);  // no throw, no allocation
  const ControllerData& d = ctrl.data();
  std::printf("status %u, contact rank %d/%d (condition %.3g), task rank %d/%d\n", status,
              d.contact.report.rank, d.contact.report.rows, d.contact.report.condition,
              d.motion.report.rank, d.motion.report.rows);
  std::printf("f_c* = [%.4f %.4f], F_c = [%.3f %.3f]\n", d.contact.f_star(0), d.contact.f_star(1),
              d.contact.F(0), d.contact.F(1));
  std::printf("Gamma =");
  for (int i = 0; i < 6; ++i) std::printf(" %.4f", ctrl.torque()(i));
  std::printf("\n");
  return status == kOk && ctrl.torque().allFinite() ? 0 : 1;
}
