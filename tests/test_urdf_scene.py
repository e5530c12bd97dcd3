"""A URDF robot in the scene: package:// mesh references resolved, fixed links kept as bodies
(their names are the controller's), the same joints on both sides, a short closed loop."""
import numpy as np
import pytest

import multicontact as mc
from multicontact.experiment import Experiment
from multicontact.scenario import ScenarioError, parse_scenario
from multicontact.simulation import Scene

TETRA = "v 0 0 0\nv 0.02 0 0\nv 0 0.02 0\nv 0 0 0.02\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"  # a small OBJ mesh


def _link(name, mass, length, mesh=None):
    geom = (f'<collision><geometry><mesh filename="{mesh}"/></geometry></collision>' if mesh else
            f'<collision><origin xyz="{length / 2} 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.03" '
            f'length="{length}"/></geometry></collision>')
    return (f'<link name="{name}"><inertial><origin xyz="{length / 2} 0 0"/><mass value="{mass}"/>'
            f'<inertia ixx="0.001" ixy="0" ixz="0" iyy="{mass * length ** 2 / 12:.6f}" iyz="0" '
            f'izz="{mass * length ** 2 / 12:.6f}"/></inertial>{geom}'
            f'<visual><geometry><mesh filename="package://mypkg/meshes/missing.dae"/></geometry></visual></link>')


def _joint(name, parent, child, x):
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{x} 0 0"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>'
            f'<dynamics damping="0.2" friction="0.1"/></joint>')


def _urdf(tmp_path):
    pkg = tmp_path / "mypkg"
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    (pkg / "meshes" / "tetra.obj").write_text(TETRA)
    body = ('<link name="world"/><link name="base"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" '
            'ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'
            '<joint name="fix" type="fixed"><parent link="world"/><child link="base"/><origin xyz="0 0 0.5"/></joint>'
            + _link("link1", 3.0, 0.4, mesh="package://mypkg/meshes/tetra.obj") + _joint("shoulder", "base", "link1", 0.0)
            + _link("link2", 2.0, 0.3) + _joint("elbow", "link1", "link2", 0.4)
            + _link("link3", 0.5, 0.15) + _joint("wrist", "link2", "link3", 0.3)
            + '<link name="tool"/><joint name="tool_fix" type="fixed"><parent link="link3"/><child link="tool"/>'
              '<origin xyz="0.15 0 0"/></joint>')
    f = pkg / "urdf" / "arm.urdf"
    f.write_text(f'<?xml version="1.0"?><robot name="arm3">{body}</robot>')
    return f


def _scenario(urdf, **robot):
    d = {"robot": {"model": str(urdf), "q0": [-0.5, 1.2, 0.9], **robot},
         "geometry": {"tip": {"link": "tool", "type": "sphere", "pos": [0.03, 0, 0], "radius": 0.04}},  # beyond link3's cylinder
         "objects": {"table": {"type": "box", "half_sizes": [0.3, 0.3, 0.02], "touch": "tip", "normal": [0, 0, -1],
                               "mount": "spring", "stiffness": 4000.0}},
         "sensors": {"cell": {"type": "load_cell", "object": "table", "noise_variance": 0.0}},
         "contacts": [{"name": "tip", "geometry": "tip", "object": "table", "sensor": "cell",
                       "model_stiffness": 5000.0, "command": {"type": "hold", "value": 5.0}}],
         "tasks": [{"name": "tip_x", "type": "point", "link": "tool", "point": [0.03, 0, 0], "axes": [[1, 0, 0]]}],
         "posture": {"kp": 100.0, "kd": 20.0}}
    return parse_scenario(d, urdf.parent / "s.toml")


def test_urdf_robot_runs_with_the_controller(tmp_path):
    urdf = _urdf(tmp_path)
    sc = _scenario(urdf)
    scene = Scene(sc)
    assert scene.joint_names == list(mc.RobotModel.from_file(str(urdf)).joint_names) == ["shoulder", "elbow", "wrist"]
    assert scene.geometry["tip"].link == "tool"  # a fixed link kept as a body
    m = scene.model
    assert m.dof_frictionloss[:3].tolist() == pytest.approx([0.1] * 3)  # URDF <dynamics friction>: plant only
    assert any(m.geom_type[g] == 7 for g in range(m.ngeom))  # the package:// mesh (mjGEOM_MESH) loaded
    L = Experiment(sc, duration=1.5).run().log
    after = L["t"] > 1.0
    assert (L["ncontacts"][after] > 0).all()
    assert np.abs(L["f_true"][after, 0] - 5.0).max() < 0.1


def test_unresolvable_package_uri(tmp_path):
    urdf = _urdf(tmp_path)
    urdf.write_text(urdf.read_text().replace("package://mypkg/meshes/tetra.obj", "package://otherpkg/x.stl"))
    with pytest.raises(ScenarioError, match=r"\[robot\.model\].*cannot resolve 'package://otherpkg/x.stl'"):
        Experiment(_scenario(urdf), duration=0.01)


def test_stated_friction_reads_the_urdfs_dynamics(tmp_path):
    """joint_friction = "stated" on a URDF robot: its <dynamics friction damping> as MuJoCo imports them, named
    in the controller's joint order, whatever the scenario's plant-only friction_scale."""
    from multicontact.friction_id import stated_friction
    urdf = _urdf(tmp_path)
    est = stated_friction(_scenario(urdf, friction_scale=0.5), robot=mc.RobotModel.from_file(str(urdf)))
    assert est.joints == ["shoulder", "elbow", "wrist"]
    assert est.coulomb.tolist() == pytest.approx([0.1] * 3) and est.viscous.tolist() == pytest.approx([0.2] * 3)


def test_package_uri_through_ros_package_path(tmp_path, monkeypatch):
    """package://PKG/... is looked up in ROS_PACKAGE_PATH's folders first, then above the URDF: a package outside
    the URDF's ancestors is found only through the variable, and the variable's copy wins over the ancestor's."""
    from multicontact.simulation.scene import SceneError, _resolve_uri
    urdf = _urdf(tmp_path)
    other = tmp_path / "ws" / "src" / "otherpkg" / "meshes"
    other.mkdir(parents=True)
    (other / "x.obj").write_text(TETRA)
    urdf.write_text(urdf.read_text().replace("package://mypkg/meshes/tetra.obj", "package://otherpkg/meshes/x.obj"))
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    with pytest.raises(SceneError, match="cannot resolve 'package://otherpkg/meshes/x.obj'"):
        Scene(_scenario(urdf))
    monkeypatch.setenv("ROS_PACKAGE_PATH", f"{tmp_path / 'nowhere'}{__import__('os').pathsep}{tmp_path / 'ws' / 'src'}")
    m = Scene(_scenario(urdf)).model
    assert any(m.geom_type[g] == 7 for g in range(m.ngeom))  # the mesh loaded from the variable's folder
    shadow = tmp_path / "ws" / "src" / "mypkg" / "meshes"  # a second mypkg on the path: it comes before the ancestor
    shadow.mkdir(parents=True)
    (shadow / "tetra.obj").write_text(TETRA)
    assert _resolve_uri("package://mypkg/meshes/tetra.obj", urdf) == (shadow / "tetra.obj").resolve()
    monkeypatch.delenv("ROS_PACKAGE_PATH")
    assert _resolve_uri("package://mypkg/meshes/tetra.obj", urdf) == (tmp_path / "mypkg" / "meshes" / "tetra.obj").resolve()
