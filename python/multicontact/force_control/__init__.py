"""Per-contact force controllers (seed paper section 3): active observer (AOB), the plain
Kalman/state-feedback baseline (AOB with q_p = 0) and PI force control with velocity
damping; the noise-aware choice of the observer's Q (observer_design) and the on-line
stiffness estimate (AobParams.stiffness). The controllers are the C++ classes of multicontact._core; this package holds
the design side (gains from a specification) and the design report."""
import enum as _enum

from multicontact._core import SENSOR_FAULT_FLAGS as _SENSOR_FAULT_FLAGS
from multicontact._core import (  # noqa: F401
    Aob,
    AobParams,
    ForceController,
    ForceStatus,
    PiForceController,
    PiForceParams,
    StiffnessEstimatorParams,
    aob_discretize,
    aob_reference_gain,
    simulate_discrete_plant,
)

from .design import (  # noqa: F401
    DEFAULT_Q,
    PLAUSIBILITY_KEYS,
    SETTLING_2PCT,
    STIFFNESS_KEYS,
    VARIANCE_ESTIMATORS,
    AobDesign,
    PiDesign,
    ackermann,
    aob_params,
    augment,
    closed_form_gains,
    design_aob,
    design_pi,
    discretize,
    make_aob,
    make_pi,
    make_state_feedback,
    steady_state_kalman_gain,
    stiffness_params,
    wn_from_settling_time,
)
from .observer_design import ObserverTradeoff, noise_aware_q, observer_tradeoff  # noqa: F401

SensorFault = _enum.IntFlag("SensorFault", {name: value for name, value in _SENSOR_FAULT_FLAGS})
SensorFault.__doc__ = ("Bits of ForceController.sensor_faults(): the last reading was missing "
                       "(DROPOUT), failed the innovation gate (INNOVATION), was frozen (STUCK), "
                       "or its correction was bounded after a dropout (RECOVERING).")
