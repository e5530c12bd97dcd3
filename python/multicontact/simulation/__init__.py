"""The MuJoCo simulation of a scenario: the scene (robot, contact geometry, objects, sensors:
scene.py), the plant (physics, servo timing, torque delay: plant.py), and the one sensing path
(sensors, noise, contact geometry estimation, ground truth: sensing.py)."""
from .scene import ObjectInfo, RobotGeometry, Scene, SceneError, SensorInfo, SupportInfo, resolve_robot_file
from .plant import Plant
from .sensing import Sensing
from . import contact_geometry

__all__ = ["ObjectInfo", "RobotGeometry", "Scene", "SceneError", "SensorInfo", "SupportInfo", "resolve_robot_file", "Plant",
           "Sensing", "contact_geometry"]
