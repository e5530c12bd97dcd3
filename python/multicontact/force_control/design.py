"""Design of the per-contact force controllers (seed paper section 3, docs/design/aob.md).

Design side only: gains are computed here (numpy/scipy), the controllers themselves are
the C++ classes of :mod:`multicontact._core` (:class:`Aob`, :class:`PiForceController`),
built from a design with :func:`make_aob`, :func:`make_state_feedback`, :func:`make_pi`.
The discretisation used here is the C++ one (``aob_discretize``), so design and observer
share one model.

Units: forces N, stiffness N/m, time s; u is the commanded acceleration along the contact
normal (m/s^2), so L1 is in (m/s^2)/N, L2 in (m/s^2)/(N/s), L3 dimensionless.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import scipy.linalg

from multicontact import _core
from multicontact._core import (Aob, AobParams, PiForceController, PiForceParams,
                                StiffnessEstimatorParams, aob_discretize)

#: 2 % settling time of a critically damped continuous pair: t_s = SETTLING_2PCT / wn
#: (root of (1 + x) e^-x = 0.02). Our choice of mapping (aob.md section 4), defined once
#: in the C++ core (multicontact::kAobSettling2Pct).
SETTLING_2PCT = float(_core.AOB_SETTLING_2PCT)
#: A settling time shorter than this many servo periods is rejected (C++: kAobMinSettlingSamples).
MIN_SETTLING_SAMPLES = int(_core.AOB_MIN_SETTLING_SAMPLES)
#: Default observer noise (aob.md section 3/5; q_p = 1 is our choice, see make_aob).
DEFAULT_Q = (1e-3, 1e-12, 1e-12, 1.0)
#: The sensor-plausibility parameters of AobParams (aob.md section 8).
PLAUSIBILITY_KEYS = ("gate", "gate_floor", "gate_accept", "stuck_samples", "max_abs_reading",
                     "v_max", "v_time")
#: The command-aware process noise of AobParams (aob.md section 11): q_p raised after a command edge.
COMMAND_AWARE_KEYS = ("q_p_edge", "edge_time", "edge_min")
#: The velocity-aided observer of AobParams (aob.md section 12): v_normal as a measurement of f_dot / k_s.
VELOCITY_KEYS = ("velocity_variance",)
#: Its measurement's stiffness from the on-line estimate (aob.md section 13), set on AobParams after construction.
VELOCITY_STIFFNESS_KEYS = ("velocity_stiffness", "velocity_stiffness_time", "velocity_stiffness_confidence",
                           "velocity_stiffness_range")
#: The on-line variance estimators (aob.md sections 3 and 9); the first is the default.
VARIANCE_ESTIMATORS = ("differences", "readings")
#: The options of the on-line stiffness estimation (StiffnessEstimatorParams, aob.md section 10).
STIFFNESS_KEYS = ("k_min", "k_max", "time_constant", "v_min", "redesign_fraction", "significance", "f_min",
                  "consistency")


def _positive(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be finite and > 0 (got {value!r})")
    return v


def wn_from_settling_time(settling_time: float) -> float:
    """Natural frequency of a critically damped pair with the given 2 % settling time."""
    return SETTLING_2PCT / _positive("settling_time", settling_time)


def discretize(h: float, ks: float, Td: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(Phi_d, Gam_d) of f_ddot = ks u with input delay Td (default h); the C++ model."""
    Td = h if Td is None else Td
    Phi, Gam = aob_discretize(float(h), float(ks), float(Td))
    return np.asarray(Phi), np.asarray(Gam).reshape(-1)


def augment(Phi_d: np.ndarray, Gam_d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Active-state augmentation: (Phi_r, Gam_r, C_r) of aob.md section 3."""
    n = Phi_d.shape[0]
    Phi_r = np.zeros((n + 1, n + 1))
    Phi_r[:n, :n] = Phi_d
    Phi_r[:n, n] = Gam_d
    Phi_r[n, n] = 1.0
    Gam_r = np.concatenate([Gam_d, [0.0]])
    C_r = np.zeros(n + 1)
    C_r[0] = 1.0
    return Phi_r, Gam_r, C_r


def _check_poles(poles: Sequence[complex], n: int) -> np.ndarray:
    p = np.asarray(poles, dtype=complex).reshape(-1)
    if p.size != n:
        raise ValueError(f"need {n} closed-loop poles, got {p.size}")
    if not np.all(np.isfinite(p)):
        raise ValueError("poles must be finite")
    if np.any(np.abs(p) >= 1.0):
        raise ValueError(f"poles must lie inside the unit circle (got {p})")
    if not np.allclose(np.sort_complex(p), np.sort_complex(p.conj()), atol=1e-12):
        raise ValueError("complex poles must come in conjugate pairs")
    return p


def ackermann(Phi: np.ndarray, Gam: np.ndarray, poles: Sequence[complex]) -> np.ndarray:
    """Single-input pole placement: L = e_n^T W_c^-1 phi(Phi), eig(Phi - Gam L) = poles.

    Handles repeated poles (unlike scipy.signal.place_poles)."""
    Phi = np.asarray(Phi, dtype=float)
    Gam = np.asarray(Gam, dtype=float).reshape(-1)
    n = Phi.shape[0]
    p = _check_poles(poles, n)
    W = np.column_stack([np.linalg.matrix_power(Phi, i) @ Gam for i in range(n)])
    if np.linalg.matrix_rank(W) < n:
        raise ValueError("(Phi, Gam) is not controllable")
    coeffs = np.real(np.poly(p))  # z^n + c1 z^(n-1) + ... + cn
    phi = np.zeros_like(Phi)
    for c in coeffs:
        phi = phi @ Phi + c * np.eye(n)
    e_n = np.zeros(n)
    e_n[-1] = 1.0
    return np.linalg.solve(W.T, e_n) @ phi


def closed_form_gains(wn: float, ks: float, h: float) -> np.ndarray:
    """L for Td = h, double pole at exp(-wn h) and the delay pole at 0 (aob.md section 4):
    the C++ core's formula (multicontact::aobClosedFormGains), the one the C++ aobDesign uses."""
    return np.asarray(_core.aob_closed_form_gains(_positive("wn", wn), _positive("ks", ks), _positive("h", h)),
                      dtype=float).reshape(-1)


@dataclass(frozen=True)
class AobDesign:
    """State-feedback design of one contact row (gains for :class:`multicontact._core.Aob`)."""

    h: float
    ks: float
    Td: float
    settling_time: float
    wn: float
    poles: tuple
    L: np.ndarray
    Lc: float
    Phi_d: np.ndarray = field(repr=False)
    Gam_d: np.ndarray = field(repr=False)

    def nominal_closed_loop(self) -> tuple[np.ndarray, np.ndarray]:
        """(num, den) of F(z)/F_d(z) in descending powers of z (nominal model)."""
        Acl = self.Phi_d - np.outer(self.Gam_d, self.L)
        den = np.real(np.poly(Acl))
        # num(z) = Lc * C adj(zI - Acl) Gam  ==  Lc * (det(zI - Acl + Gam C) - det(zI - Acl))
        n = Acl.shape[0]
        C = np.zeros(n)
        C[0] = 1.0
        num = self.Lc * (np.real(np.poly(Acl - np.outer(self.Gam_d, C))) - den)
        return num, den


def design_aob(settling_time: float, ks: float, h: float, Td: float | None = None,
               poles: Sequence[complex] | None = None) -> AobDesign:
    """L and Lc from a 2 % settling time (critically damped pair at exp(-wn h), the delay
    state's pole at 0), or from explicit closed-loop ``poles`` (n = 3 with a delay state,
    2 for Td = 0; ``settling_time`` then only sets the reported wn).

    With the default poles and Td = h the gains are the C++ core's (``aob_design``, the one
    settling time -> gains formula); other poles or delays are placed by Ackermann's formula."""
    h = _positive("h", h)
    ks = _positive("ks", ks)
    settling_time = _positive("settling_time", settling_time)
    if settling_time < MIN_SETTLING_SAMPLES * h:
        raise ValueError(
            f"settling_time {settling_time} s is shorter than {MIN_SETTLING_SAMPLES} servo "
            f"periods (h = {h} s): not realisable with this sampling")
    Td = h if Td is None else float(Td)
    Phi_d, Gam_d = discretize(h, ks, Td)
    n = Phi_d.shape[0]
    wn = wn_from_settling_time(settling_time)
    closed_form = poles is None and Td == h
    if poles is None:
        a = math.exp(-wn * h)
        poles = (a, a, 0.0) if n == 3 else (a, a)
    p = _check_poles(poles, n)
    if closed_form:
        L = np.asarray(_core.aob_design(settling_time, ks, h).L, dtype=float).reshape(-1)
    else:
        L = ackermann(Phi_d, Gam_d, p)
    Lc = _core.aob_reference_gain(Phi_d, Gam_d, L)  # Lc = [C (I - Phi + Gam L)^-1 Gam]^-1, the core's
    return AobDesign(h=h, ks=ks, Td=Td, settling_time=settling_time, wn=wn,
                     poles=tuple(complex(x) if np.iscomplex(x) else float(np.real(x)) for x in p),
                     L=L, Lc=float(Lc), Phi_d=Phi_d, Gam_d=Gam_d)


def steady_state_kalman_gain(Phi_r: np.ndarray, C_r: np.ndarray, Q: Sequence[float],
                             R: float) -> tuple[np.ndarray, np.ndarray]:
    """(K, P) of the fixed-R observer in steady state (scipy.linalg.solve_discrete_are);
    P is the a-posteriori covariance, as in the C++ recursion."""
    Qm = np.diag(np.asarray(Q, dtype=float))
    C = np.asarray(C_r, dtype=float).reshape(1, -1)
    P1 = scipy.linalg.solve_discrete_are(Phi_r.T, C.T, Qm, np.array([[float(R)]]))
    K = (P1 @ C.T / (C @ P1 @ C.T + R)).reshape(-1)
    P = P1 - np.outer(K, C @ P1)
    return K, P


@dataclass(frozen=True)
class PiDesign:
    """PI + velocity damping gains: triple pole at -wn for the model stiffness ks."""

    h: float
    ks: float
    wn: float
    kp: float
    ki: float
    kv: float


def design_pi(ks: float, h: float, settling_time: float | None = None,
              wn: float | None = None) -> PiDesign:
    """s^3 + kv s^2 + ks kp s + ks ki = (s + wn)^3 (aob.md section 6).

    wn given directly, or from the settling time by the same mapping as the AOB
    (wn = 5.8335 / settling_time), so that both are designed for the same speed."""
    ks = _positive("ks", ks)
    h = _positive("h", h)
    if wn is None:
        if settling_time is None:
            raise ValueError("design_pi needs settling_time or wn")
        settling_time = _positive("settling_time", settling_time)
        if settling_time < MIN_SETTLING_SAMPLES * h:
            raise ValueError(
                f"settling_time {settling_time} s is shorter than {MIN_SETTLING_SAMPLES} "
                f"servo periods (h = {h} s)")
        wn = wn_from_settling_time(settling_time)
    wn = _positive("wn", wn)
    return PiDesign(h=h, ks=ks, wn=wn, kp=3 * wn**2 / ks, ki=wn**3 / ks, kv=3 * wn)


def stiffness_params(stiffness_estimation: bool | Mapping = False) -> StiffnessEstimatorParams:
    """StiffnessEstimatorParams: False (off), True (on, defaults) or a mapping of
    STIFFNESS_KEYS (on, those values; e.g. {"k_min": 1500.0, "k_max": 24000.0})."""
    if isinstance(stiffness_estimation, Mapping):
        unknown = sorted(set(stiffness_estimation) - set(STIFFNESS_KEYS))
        if unknown:
            raise ValueError(f"unknown stiffness-estimation option(s) {unknown}; known: {list(STIFFNESS_KEYS)}")
        return StiffnessEstimatorParams(enabled=True, **{k: float(v) for k, v in stiffness_estimation.items()})
    if not isinstance(stiffness_estimation, (bool, np.bool_)):
        raise ValueError(f"stiffness_estimation must be a bool or a mapping of {list(STIFFNESS_KEYS)} "
                         f"(got {stiffness_estimation!r})")
    return StiffnessEstimatorParams(enabled=bool(stiffness_estimation))


def aob_params(design: AobDesign, Q: Sequence[float] = DEFAULT_Q, window: int = 50,
               R_floor: float = 1e-4, R_init: float = 1.0, fixed_R: bool = False,
               q_p: float | None = None, stiffness_estimation: bool | Mapping = False,
               variance: str = "differences", **plausibility) -> AobParams:
    """AobParams from a design. Q = [q_f, q_fdot, q_u, q_p]; ``q_p`` overrides Q[3].
    ``variance``: the on-line R from the readings' second differences ("differences", aob.md
    section 9) or the paper's sample variance of the readings ("readings"; section 3).
    ``stiffness_estimation``: see :func:`stiffness_params` (aob.md section 10).
    ``plausibility``: the sensor checks and bounds of AobParams (gate, gate_floor,
    gate_accept, stuck_samples, max_abs_reading, v_max, v_time; aob.md section 8) and the
    command-aware process noise (q_p_edge, edge_time, edge_min; section 11) and the velocity-aided
    observer (velocity_variance; section 12; its k_s from the estimate: VELOCITY_STIFFNESS_KEYS, section 13)."""
    q = [float(x) for x in Q]
    if len(q) != 4:
        raise ValueError(f"Q must have 4 entries [q_f, q_fdot, q_u, q_p], got {len(q)}")
    if q_p is not None:
        q[3] = float(q_p)
    if variance not in VARIANCE_ESTIMATORS:
        raise ValueError(f"variance must be one of {list(VARIANCE_ESTIMATORS)} (got {variance!r})")
    known = PLAUSIBILITY_KEYS + COMMAND_AWARE_KEYS + VELOCITY_KEYS + VELOCITY_STIFFNESS_KEYS
    unknown = sorted(set(plausibility) - set(known))
    if unknown:
        raise ValueError(f"unknown AOB parameter(s) {unknown}; known: {list(known)}")
    vs = {k: plausibility.pop(k) for k in VELOCITY_STIFFNESS_KEYS if k in plausibility}
    p = AobParams(h=design.h, ks=design.ks, Td=design.Td, L=np.asarray(design.L, float),
                     Lc=design.Lc, Q=np.asarray(q), window=int(window), R_floor=R_floor,
                     R_init=R_init, fixed_R=fixed_R, variance_from_readings=variance == "readings",
                     stiffness=stiffness_params(stiffness_estimation),
                     **plausibility)
    for k, v in vs.items():  # validated by the Aob constructor
        setattr(p, k, np.asarray(v, float) if k == "velocity_stiffness_range" else v)
    return p


def make_aob(design: AobDesign, Q: Sequence[float] = DEFAULT_Q, window: int = 50,
             R_floor: float = 1e-4, R_init: float = 1.0, fixed_R: bool = False,
             q_p: float | None = None, stiffness_estimation: bool | Mapping = False,
             variance: str = "differences", **plausibility) -> Aob:
    """The C++ active observer for a design (``stiffness_estimation``, ``variance`` and
    ``plausibility`` as :func:`aob_params`)."""
    return Aob(aob_params(design, Q, window, R_floor, R_init, fixed_R, q_p, stiffness_estimation,
                          variance, **plausibility))


def make_state_feedback(design: AobDesign, Q: Sequence[float] = DEFAULT_Q, **kw) -> Aob:
    """Baseline: the same observer with q_p = 0 (plain Kalman filter, no active state)."""
    kw["q_p"] = 0.0
    return make_aob(design, Q, **kw)


def make_pi(design: PiDesign, **plausibility) -> PiForceController:
    """The C++ PI force controller for a design; ``plausibility``: stuck_samples,
    max_abs_reading (PiForceParams)."""
    return PiForceController(PiForceParams(kp=design.kp, ki=design.ki, kv=design.kv, h=design.h,
                                           **plausibility))
