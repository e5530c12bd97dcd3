"""Quick start: the PUMA560 of the paper's section 4.2 with three contacts on two links
(forearm, and two tool tips on a table and a board), the forearm point held along the
link and joint 4 as motion tasks in the contact null space. Prints the contact-space
quantities and the torque of one servo cycle.

    python examples/quickstart.py
"""
import numpy as np

import multicontact as mc
from multicontact.force_control import design_aob, make_aob

robot = mc.load_robot("puma560")
ctrl = mc.Controller(robot)

# Contacts (eq. 1-2): point in the link frame, normal in the world, robot -> environment.
ctrl.add_point_contact("forearm", "link3", [0.06, 0.20, 0.15], np.array([-1.0, 0.0, -1.0]) / np.sqrt(2))
ctrl.add_point_contact("table", "link6", [0.10, 0.0, 0.165], [0, 0, -1])  # tool tips of models/puma560.xml
ctrl.add_point_contact("board", "link6", [0.0, -0.135, 0.03], [0, -1, 0])

# One Active Observer per contact row, designed for the paper's 0.23 s settling time.
for name, ks in (("forearm", 6000.0), ("table", 6000.0), ("board", 3000.0)):
    ctrl.set_force_controller(name, 0, make_aob(design_aob(settling_time=0.23, ks=ks, h=0.002)))

# Motion tasks (eq. 17) in the null space of the contacts.
q = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])
R3, _ = robot.link_pose(q, "link3")
ctrl.add_point_task("forearm_along_link", "link3", [0.06, 0.20, 0.15], [R3[:, 1]], kp=400.0, kd=40.0)
ctrl.add_joint_task("joint4", ["joint4"], kp=400.0, kd=40.0)
ctrl.set_task_reference("joint4", [0.3])
_, p, _, _ = robot.point_kinematics(q, np.zeros(6), "link3", np.array([0.06, 0.20, 0.15]))
ctrl.set_task_reference("forearm_along_link", [R3[:, 1] @ p])

qdot = np.zeros(6)
f_measured = np.array([5.0, 5.0, 5.0])   # N, from the force sensors
f_desired = np.array([10.0, 5.0, 5.0])   # N
status = ctrl.update(q, qdot, f_measured, f_desired)

np.set_printoptions(precision=4, suppress=True)
print("status       :", mc.describe_status(status))
print("contact rows :", ctrl.contact_rows)
print("J_c          =\n", ctrl.Jc)
print("Lambda_c     =\n", ctrl.Lambda_c)
print("f_c*  (AOB)  =", ctrl.f_star, " f_c_hat =", ctrl.f_hat)
print("mu_c, p_c    =", ctrl.mu_c, ctrl.p_c)
print("F_c  (eq.11) =", ctrl.F_c)
print("Lambda_mc    =\n", ctrl.Lambda_mc)
print("F_m  (eq.23) =", ctrl.F_m)
print("Gamma (eq.25)=", ctrl.tau)
print("J_c A^-1 N_c^T max |.| =", np.abs(ctrl.Jc @ np.linalg.solve(ctrl.A, ctrl.Nc_T)).max())
print("rank report  :", ctrl.contact_report, ctrl.task_report)
