"""Per-contact force controllers (seed paper section 3): active observer (AOB), the plain
Kalman/state-feedback baseline (AOB with q_p = 0) and PI force control with velocity
damping. The controllers are the C++ classes of multicontact._core; this package holds
the design side (gains from a specification) and the design report."""
from multicontact._core import (  # noqa: F401
    Aob,
    AobParams,
    ForceController,
    ForceStatus,
    PiForceController,
    PiForceParams,
    aob_discretize,
    aob_reference_gain,
)

from .design import (  # noqa: F401
    DEFAULT_Q,
    SETTLING_2PCT,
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
    reference_gain,
    steady_state_kalman_gain,
    wn_from_settling_time,
)
