"""Paired counterfactual runs: what a contact's join, release or loss does to the other contacts.

Issue 10's goal "the other contacts move <= 0.5 N when a contact joins or leaves" is about what the
event causes. The other contact's smoothed true force also ripples by ~0.5 N with no event at all
(the 0.6 N^2 sensor noise fed back), so the change after the event against the mean before it
(metrics._others_change) mixes the event with that ripple. The paired reading runs the same scene,
same seeds, without the event's cause and takes the difference of the two runs (metrics._others_paired):
the noise sequences are the same, so the ripple cancels until the runs part.

The cause removed: for a loss after a fault started, the faults; for a join after a fault started (a
re-contact), the END of the faults: the faults that started by then last to the end of the run (the
surface stays away, the readings stay wrong), so both runs lose the contact and hold and re-approach it
alike and differ only by the re-contact (against the run without the faults the table of lose_contact had
already parted by 0.53 N before the re-contact: the joints' stick-slip changes while the board is held,
README); else, for a join, the contact's scheduled approach (it stays free); for a release, the release
(it stays loaded). The runs are identical until the cause acts (checked by ``others_paired_before``,
the largest difference over the baseline window before the event: exactly 0 for a release or a fault,
0 up to the smoothing for a re-contact after the fault's end, the approach's own effect before a touch).
"""
from __future__ import annotations

import copy
import math

from multicontact.metrics import compute_metrics, lifecycle_metrics


def counterfactual_scenario(sc, kind: str, contact: str, t: float):
    """The scenario without the cause of ``kind`` of ``contact`` at ``t`` [s]: "loss" (the faults that
    started by t removed), "recontact" (a join after a loss: the faults that started by t never end),
    "join" (a first join: the scheduled approach never starts), "release" (the release never comes);
    None if nothing scheduled or injected caused it (a first approach at t = 0, a loss before any
    fault, a re-contact after a spike alone: a spike has no end to remove, and a run without it
    never loses the contact, so no run differs by the re-contact alone)."""
    started = [f for f in sc.faults if f.kind != "start_gap" and f.t_start <= t]
    if kind == "loss":
        return sc.replace(faults=[f for f in sc.faults if f.kind == "start_gap"]) if started else None
    if kind == "recontact":
        faults = copy.deepcopy(sc.faults)
        extended = 0
        for f in faults:
            if f.kind not in ("start_gap", "spike") and f.t_start <= t:
                f.t_end, f.duration = math.inf, None
                extended += 1
        return sc.replace(faults=faults) if extended else None
    contacts = copy.deepcopy(sc.contacts)
    (c,) = [c for c in contacts if c.name == contact]
    if kind == "join" and c.approach_at > 0.0:
        c.approach_at, c.release_at = sc.duration + 1.0, None  # never approached within the run
    elif kind == "release" and c.release_at is not None:
        c.release_at = None
    else:
        return None
    return sc.replace(contacts=contacts)


def paired_runs(sc):
    """A ``paired(kind, contact, t)`` for metrics.lifecycle_metrics: runs each counterfactual of ``sc``
    once (Experiment) and returns its log."""
    from multicontact.experiment import Experiment
    cache = {}

    def paired(kind, contact, t):
        cf = counterfactual_scenario(sc, kind, contact, t)
        if cf is None:
            return None
        key = repr((cf.faults, [vars(c) for c in cf.contacts]))
        if key not in cache:
            cache[key] = Experiment(cf).run().log
        return cache[key]

    return paired


def paired_lifecycle_metrics(sc, log: dict | None = None) -> dict:
    """``compute_metrics(log)`` with the life-cycle events paired (``others_paired``); runs ``sc`` if
    no log is given."""
    from multicontact.experiment import Experiment
    L = log if log is not None else Experiment(sc).run().log
    met = compute_metrics(L)
    met["lifecycle"] = lifecycle_metrics(L, paired_runs(sc))
    return met
