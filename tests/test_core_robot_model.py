"""Robot model loading: URDF and MJCF through Pinocchio's parsers, with clear errors."""
import numpy as np
import pinocchio as pin
import pytest

import multicontact as mc

URDF = """<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0.2 0 0"/><mass value="2.0"/><inertia ixx="0.01" iyy="0.05" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="lower">
    <inertial><origin xyz="0.15 0 0"/><mass value="1.0"/><inertia ixx="0.005" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="lower"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
</robot>
"""


def test_urdf_loads_and_matches_pinocchio(tmp_path):
    path = tmp_path / "two_link.urdf"
    path.write_text(URDF)
    robot = mc.RobotModel.from_file(str(path))
    assert robot.nv == 2 and robot.joint_names == ["shoulder", "elbow"]
    assert "lower" in robot.link_names and robot.link_support("lower") == [0, 1]
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q, v = np.array([0.3, -0.7]), np.array([0.5, 1.5])
    A, b, g = robot.dynamics(q, v)
    np.testing.assert_allclose(A, pin.crba(model, data, q), atol=1e-12)
    np.testing.assert_allclose(b + g, pin.nonLinearEffects(model, data, q, v), atol=1e-12)
    # a contact on the lower link works end to end
    ctrl = mc.Controller(robot)
    ctrl.add_point_contact("tip", "lower", [0.3, 0, 0], [0, 0, -1])
    assert ctrl.compute_torques(q, v, np.array([0.1]), np.array([1.0])) == 0
    assert np.isfinite(ctrl.tau).all()


def test_unreadable_or_invalid_robot_files(tmp_path):
    with pytest.raises(ValueError, match="cannot be read"):
        mc.RobotModel.from_file(str(tmp_path / "missing.urdf"))
    bad = tmp_path / "broken.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ValueError, match="could not be parsed"):
        mc.RobotModel.from_file(str(bad))
    other = tmp_path / "robot.sdf"
    other.write_text("<sdf/>")
    with pytest.raises(ValueError, match="unknown extension"):
        mc.RobotModel.from_file(str(other))
    plain = tmp_path / "robot"
    plain.write_text("<robot/>")
    with pytest.raises(ValueError, match=r"robot file '.*robot': unknown extension '\.'"):
        mc.RobotModel.from_file(str(plain))
