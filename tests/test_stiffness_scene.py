"""On-line stiffness estimation in the sliding scene (issue 11 item 4; aob.md section 10): 4.2 moving
as `multicontact fidelity` runs it with every remedy up to the estimation (joint friction
compensation, friction extraction, every contact's stiffness_estimation = true), plant and noise
as shipped, the scenario's seed.

Before the estimator's gates the run broke down (coupling peaks of 220 N, 430 N in an earlier
build): the table tip starts a hair off its surface, the regression read the first cycles of
approach (normal velocity at zero force) as a soft spring, the AOB re-designed for the lower bound
(gains x10), the contact bounced, and every loss of contact repeated it. The true stiffness of
each contact is measured here from the simulator: MuJoCo's contact force against the contact
point's travel along the (start) normal while loaded, a straight line (residual < 0.2 N): the
mount's spring in series with MuJoCo's contact compliance."""
import copy
import math
import tomllib

import numpy as np
import pytest

from multicontact import fidelity as F
from multicontact.experiment import Experiment
from multicontact.metrics import compute_metrics
from multicontact.scenario import load_scenario, parse_scenario

NAME = "paper_4_2_moving"


@pytest.fixture(scope="module")
def run():
    sc0 = load_scenario(NAME)
    d = tomllib.loads(open(sc0.path).read())
    for f in dict(F.VARIANTS)["+ stiffness estimation"]:
        f(d)
    sc = parse_scenario(copy.deepcopy(d), sc0.path)
    ex = Experiment(sc)
    res = ex.run()
    return ex, res.log


def _true_stiffness(L, i):
    """The contact's system stiffness [N/m] from the simulator (f_true against the contact point
    along the start normal while loaded) and the fit's residual [N]."""
    t, f = L["t"], L["f_true"][:, i]
    k0 = int(np.searchsorted(t, 0.5))
    x = L["contact_point"][:, i, :] @ L["normal"][k0, i, :]
    m = (t >= 0.5) & (f > 2.0)
    A = np.c_[x[m], np.ones(m.sum())]
    coef = np.linalg.lstsq(A, f[m], rcond=None)[0]
    return coef[0], float(np.std(f[m] - A @ coef))


def test_estimation_keeps_the_sliding_contacts_safe(run):
    """No breakdown: the largest coupling peak on the other contacts stays under 2 N (measured
    0.7-1.4 N over seeds 1-6, 1.2 N at the scenario's; 1.2 N without the estimation), no true force
    beyond 20 N (commands 5-15 N), and no contact is lost after the start-up (true force > 1 N)."""
    ex, L = run
    r = F.row(compute_metrics(L))
    assert r["coupling"] <= 2.0, r
    t = L["t"]
    f = L["f_true"][t >= 0.5]
    assert np.all(np.abs(L["f_true"]) <= 20.0), np.abs(L["f_true"]).max()
    assert f.min() > 1.0, f.min(axis=0)
    assert r["settled"] >= 4, r  # the run without estimation settles 7 of 12, seeds 1-6 4.8 on average


def test_estimates_match_the_simulators_stiffness(run):
    """Every contact's model at the end (re-designed on line) lies within 10 % of its true system
    stiffness (measured: forearm 5140, table 5130, board 2770 N/m against models 6000 / 6000 /
    3000; the estimates 0-3 % off), each contact re-designed at least once or already within 10 %,
    and no fallback to the nominal model was needed (the data fit the spring)."""
    ex, L = run
    for i, (name, fc) in enumerate(zip(ex.names, ex.fcs)):
        k_true, resid = _true_stiffness(L, i)
        assert resid < 0.2, (name, resid)  # the contact is a spring: the reference is valid
        assert fc.model_stiffness == pytest.approx(k_true, rel=0.10), (name, fc.model_stiffness, k_true)
        assert fc.counts["fallbacks"] == 0, name
        assert math.isfinite(fc.stiffness_estimate)
        # the log shows the design in use cycle by cycle: the nominal model first, the controller's at the end
        ks = L["design_stiffness"][:, i]
        assert ks[0] == ex.sc.contacts[i].model_stiffness and ks[-1] == fc.model_stiffness, (name, ks[0], ks[-1])
