"""MuJoCo plant, environments, sensing and contact geometry for the PUMA560
experiments of Park & Khatib (2008), section 4.  See plant.py for the control-loop
timing and sensors.py for the force sign conventions."""
from .scene import (Q_NOMINAL, Q_NOMINAL_41, Q_NOMINAL_42, TIP_RADIUS, FOREARM_RADIUS, FOREARM_AXIS_LINK3,
                    EnvInfo, Scene, SceneConfig, Surface)
from .plant import CONTROL_DT, SUBSTEPS, Plant
from . import contact_geometry, sensors

__all__ = ["Q_NOMINAL", "Q_NOMINAL_41", "Q_NOMINAL_42", "TIP_RADIUS", "FOREARM_RADIUS", "FOREARM_AXIS_LINK3",
           "EnvInfo", "Scene", "SceneConfig", "Surface", "CONTROL_DT", "SUBSTEPS", "Plant",
           "contact_geometry", "sensors"]
