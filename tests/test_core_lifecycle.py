"""Contact life cycle (issue 10, item 1; contact_lifecycle.hpp), on the true dynamics: the
PUMA's tool tip approaches a spring surface (k = 6000 N/m along the normal, the force acting
on the robot through Pinocchio's ABA), touches, loads to the command, releases, and loses the
contact when the surface vanishes. Detection and false alarms on recorded noise."""
import numpy as np
import pinocchio as pin
import pytest

import multicontact as mc
from multicontact._core import PiForceController
from multicontact.force_control import design_aob, make_aob
from reference import PUMA

Ph = mc.ContactPhase
Q0 = np.array([0.1, np.pi / 4, -np.pi + 0.1, 0.3, -np.pi / 4 + 0.4, 0.2])
P = np.array([0.0, 0.0, 0.165])
N = np.array([0.0, 0.0, -1.0])
K, H, SUB = 6000.0, 0.002, 4
VAR = 0.6
THR = 4.0 * np.sqrt(VAR)  # the default k_sigma = 4
ROBOT = mc.load_robot("puma560")
MODEL = pin.buildModelFromMJCF(str(PUMA))
DATA = MODEL.createData()


def controller(**life):
    c = mc.Controller(ROBOT)
    c.add_point_contact("tip", "link6", P, N)
    c.set_force_controller("tip", 0, make_aob(design_aob(settling_time=0.23, ks=K, h=H)))
    c.add_orientation_task("tool", "link6", 100.0, 20.0)
    c.set_posture(Q0, 100.0, 20.0)
    c.set_contact_lifecycle("tip", period=H, noise_variance=VAR, **life)
    return c


def normal_row(q, v):
    J, pos, vel, _ = ROBOT.point_kinematics(q, v, "link6", P)
    return N @ J, N @ pos, N @ vel


class Loop:
    """Servo loop at 500 Hz, plant at 2 kHz (torque held): the surface is a spring along the
    normal at `surface` (None: gone); `push` an extra force on the tip along the normal."""

    def __init__(self, c, gap=0.005, noise=0.0, seed=0):
        self.c, self.q, self.v = c, Q0.copy(), np.zeros(6)
        self.surface = normal_row(Q0, np.zeros(6))[1] + gap
        self.noise, self.rng = noise, np.random.default_rng(seed)
        self.push = 0.0
        self.log = []

    def force(self, q, v):
        _, pos, _ = normal_row(q, v)
        return 0.0 if self.surface is None else K * max(0.0, pos - self.surface)

    def step(self, cmd):
        f = self.force(self.q, self.v)
        y = f + (self.rng.normal(0, np.sqrt(self.noise)) if self.noise else 0.0)
        status = self.c.update(self.q, self.v, np.array([y]), np.array([cmd]))
        tau = self.c.tau.copy()
        self.log.append(dict(f=f, y=y, phase=self.c.contact_phase("tip"), status=status, tau=tau,
                             vn=normal_row(self.q, self.v)[2], rows=self.c.Jc.shape[0]))
        for _ in range(SUB):
            Jn, _, _ = normal_row(self.q, self.v)
            fe = self.force(self.q, self.v) + self.push
            a = pin.aba(MODEL, DATA, self.q, self.v, tau - Jn * fe)
            self.v = self.v + (H / SUB) * a
            self.q = self.q + (H / SUB) * self.v

    def run(self, seconds, cmd=10.0):
        for _ in range(int(round(seconds / H))):
            self.step(cmd)

    def series(self, key):
        return np.array([e[key] for e in self.log])


def test_make_load_release():
    """free -> approaching (2 cm/s from 5 mm) -> touching -> loaded (10 N) -> releasing -> free."""
    c = controller()
    loop = Loop(c)
    assert c.contact_phase("tip") == Ph.FREE
    loop.run(0.1)
    assert c.Jc.shape[0] == 0  # free: the row is not in the contact space
    c.approach("tip", 0.02)
    loop.run(0.2)
    assert c.contact_phase("tip") == Ph.APPROACHING
    vn = loop.series("vn")
    assert abs(vn[-1] - 0.02) < 1e-3  # the guarded move at its commanded speed
    loop.run(0.8)
    f, ph = loop.series("f"), loop.series("phase")
    k_cross = int(np.argmax(f > THR))
    k_touch = int(np.argmax(ph == Ph.TOUCHING))
    assert 0 < k_touch - k_cross + 1 <= 2  # detected within 2 servo periods of the crossing
    assert ph[k_touch + 1] == Ph.LOADED and loop.log[k_touch]["rows"] == 1
    assert f.max() <= 1.05 * 10.0  # the first force peak after the impact (the goal: 1.5x)
    assert abs(f[-1] - 10.0) < 0.2 and c.contact_phase("tip") == Ph.LOADED
    c.release("tip")
    assert c.contact_phase("tip") == Ph.RELEASING
    loop.run(0.6)
    ph = loop.series("phase")
    assert c.contact_phase("tip") == Ph.FREE and c.Jc.shape[0] == 0
    assert not any(e["status"] & (mc.Status.CONTACT_LOST | mc.Status.SAFE_STOP) for e in loop.log)


def test_joining_and_leaving_are_bumpless():
    """A row joining or leaving changes the torque by no more than ||J_n|| |f| (the force the
    row starts or stops compensating: the touch force, the force left after the release
    ramp, below the threshold), with the posture holding the current pose."""
    c = controller()
    loop = Loop(c)
    c.approach("tip", 0.02)
    loop.run(0.8)
    c.set_posture(loop.q.copy(), 100.0, 20.0)
    loop.run(0.2)
    c.release("tip")
    loop.run(0.6)
    ph = loop.series("phase")
    changes = [k for k in range(1, len(ph)) if (ph[k] in (Ph.TOUCHING, Ph.FREE)) and ph[k] != ph[k - 1]]
    assert len(changes) == 2
    for k in changes:
        e, prev = loop.log[k], loop.log[k - 1]
        jump = np.linalg.norm(e["tau"] - prev["tau"])
        Jn = np.linalg.norm(normal_row(Q0, np.zeros(6))[0])
        f = max(e["f"], prev["f"])
        assert f < 1.2 * THR  # at a join the touch force, at a leave what the ramp left
        assert jump <= Jn * f, (k, jump, Jn * f)


def test_detection_on_recorded_noise():
    """With 0.6 N^2 of noise: 20 approaches, each touch declared while the true force is
    above zero (no detection before the contact) and at most 3 periods after the true force
    crossed the threshold; the noise-only false-alarm rate is tested below."""
    late = []
    for seed in range(20):
        c = controller()
        loop = Loop(c, noise=VAR, seed=seed)
        c.approach("tip", 0.02)
        loop.run(0.45)
        f, ph = loop.series("f"), loop.series("phase")
        k_touch = int(np.argmax(ph == Ph.TOUCHING))
        assert ph[k_touch] == Ph.TOUCHING
        assert f[k_touch] > 0.0
        late.append(k_touch - int(np.argmax(f > THR)) + 1)
    assert max(late) <= 3 and np.median(late) <= 2, late


def test_no_false_detection_in_a_million_noise_samples():
    """10^6 readings of zero-mean noise of variance 0.6 N^2 (seeded) while approaching at a
    standstill: never declared touching (threshold: mean of two readings > 4 sigma)."""
    c = controller()
    c.approach("tip", 0.02)
    rng = np.random.default_rng(2008)
    noise = rng.normal(0.0, np.sqrt(VAR), 1_000_000)
    assert np.var(noise) == pytest.approx(VAR, rel=0.01)
    q, v, fd = Q0, np.zeros(6), np.array([10.0])
    y = np.zeros(1)
    for x in noise:
        y[0] = x
        c.update(q, v, y, fd)
    assert c.contact_phase("tip") == Ph.APPROACHING
    # the threshold is not loose: the same readings with a 2 sigma threshold would trip
    c2 = controller(k_sigma=2.0)
    c2.approach("tip", 0.02)
    for x in noise[:5000]:
        y[0] = x
        c2.update(q, v, y, fd)
    assert c2.contact_phase("tip") != Ph.APPROACHING  # falsely touched (and then lost)


def test_no_false_loss_in_a_million_noise_samples():
    """Loaded at 5 N (the fault campaign's small command, loss_fraction 0.1), 10^6 readings of 5 N plus
    noise of variance 0.6 N^2 (seeded) at a standstill: never declared lost. The fast test reads the mean
    of two readings at k sigma below its 5-period low-pass and each reading alone at sqrt(2) k sigma (a
    false alarm per sample Q(sqrt(2) k) = 7.6e-9 each at k = 4); at k = 2 (and fast_loss_fraction 0.8, so that
    the level is k sigma's) the same readings trip it."""
    q, v, fd = Q0, np.zeros(6), np.array([5.0])
    rng = np.random.default_rng(2009)
    noise = 5.0 + rng.normal(0.0, np.sqrt(VAR), 1_000_000)
    y = np.zeros(1)

    def loaded(**life):
        c = controller(loss_fraction=0.1, **life)
        c.approach("tip", 0.02)
        for i in range(200):  # touched at once, the ramp done (a bit-identical reading would be stuck)
            y[0] = 5.0 + 1e-3 * (-1) ** i
            c.update(q, v, y, fd)
        assert c.contact_phase("tip") == Ph.LOADED
        return c

    c = loaded()
    seen = 0
    for x in noise:
        y[0] = x
        seen |= c.update(q, v, y, fd)
    assert c.contact_phase("tip") == Ph.LOADED
    assert not seen & (mc.Status.SAFE_STOP | mc.Status.CONTACT_LOST)  # the life cycle ran every cycle
    c = loaded(k_sigma=2.0, fast_loss_fraction=0.8)
    for x in noise[:20000]:
        y[0] = x
        c.update(q, v, y, fd)
        if c.contact_phase("tip") == Ph.LOST:
            break
    assert c.contact_phase("tip") == Ph.LOST


def test_loss_path():
    """Loaded at 10 N, the surface vanishes: lost within 2 servo periods, the row leaves the
    contact space at once, CONTACT_LOST is reported, the damping row holds the link: its
    normal velocity decays on the true dynamics."""
    c = controller()
    loop = Loop(c)
    c.approach("tip", 0.02)
    loop.run(1.0)
    assert c.contact_phase("tip") == Ph.LOADED
    k0 = len(loop.log)
    loop.surface = None
    loop.run(0.5)
    ph = loop.series("phase")[k0:]
    k_lost = int(np.argmax(ph == Ph.LOST))
    assert ph[k_lost] == Ph.LOST and k_lost + 1 <= 2  # the force vanished before cycle k0
    e = loop.log[k0 + k_lost]
    assert e["rows"] == 0 and e["status"] & mc.Status.CONTACT_LOST
    vn = np.abs(loop.series("vn")[k0:])
    peak = vn.max()
    # held: the normal velocity has decayed (declared in the cycle the force vanished, by the reading alone,
    # the link hardly starts moving: 6e-7 m/s; a cycle later it reached a few mm/s)
    assert vn[-1] < 0.05 * peak or peak < 1e-5
    assert not c.safe_stop
    # re-contact: the surface returns, approach again, loaded again without divergence
    loop.surface = normal_row(loop.q, loop.v)[1] + 0.003
    c.approach("tip", 0.02)
    loop.run(1.0)
    assert c.contact_phase("tip") == Ph.LOADED and abs(loop.log[-1]["f"] - 10.0) < 0.3


@pytest.mark.parametrize("gain", [20.0, 40.0])
def test_a_lost_contacts_damping_row_brakes_the_link(gain):
    """Lost, the link kicked along the normal (5 cm/s, the surface gone): the hold row f^* = -k_a v_n
    brakes it as the decoupled unit-mass system it is, on the true dynamics (Pinocchio's ABA): each
    servo period's held acceleration -k_a v_n scales v_n by (1 - h k_a), so after 0.1 s the speed is
    (1 - h k_a)^50 of the kick's (~exp(-0.1 k_a); the loss itself is declared before the link moves:
    test_loss_path)."""
    c = controller(approach_gain=gain)
    loop = Loop(c)
    c.approach("tip", 0.02)
    loop.run(1.0)
    loop.surface = None
    loop.run(0.02)
    assert c.contact_phase("tip") == Ph.LOST
    J = normal_row(loop.q, loop.v)[0]
    loop.v = loop.v + J / (J @ J) * 0.05  # v_n += 5 cm/s, into where the surface was
    v0 = normal_row(loop.q, loop.v)[2]
    loop.run(0.1)
    ratio = normal_row(loop.q, loop.v)[2] / v0
    assert ratio == pytest.approx((1 - H * gain) ** 50, rel=0.05), ratio
    assert c.contact_phase("tip") == Ph.LOST and not c.safe_stop


def test_a_failed_hold_enters_the_safe_stop():
    """Lost, and the link keeps moving away (a 60 N pull the damping row cannot stop within
    hold_time): the controller enters the latched safe stop."""
    c = controller()
    loop = Loop(c)
    c.approach("tip", 0.02)
    loop.run(1.0)
    loop.surface = None
    loop.push = -60.0
    loop.run(0.4)
    assert c.safe_stop and c.safe_stop_reason == ["hold_failed"]
    assert loop.log[-1]["status"] & mc.Status.SAFE_STOP


def test_normal_velocity_bound_in_force_control():
    """In force control a normal speed beyond max_normal_speed adds a damping along the
    normal: f_c^* = u - d (v_n - v_max) (a PI controller, whose u does not read v_n)."""
    def loaded():
        c = mc.Controller(ROBOT)
        c.add_point_contact("tip", "link6", P, N)
        c.set_force_controller("tip", 0, PiForceController(1.0, 0.0, 0.0, H))
        c.set_contact_lifecycle("tip", period=H, noise_variance=VAR)
        c.approach("tip", 0.02)
        c.update(Q0, np.zeros(6), np.array([5.0]), np.array([10.0]))
        c.update(Q0, np.zeros(6), np.array([5.0]), np.array([10.0]))
        assert c.contact_phase("tip") == Ph.LOADED
        return c
    J = normal_row(Q0, np.zeros(6))[0]
    v = J / (J @ J) * 0.2  # v_n = 0.2 m/s
    slow, fast = loaded(), loaded()
    s0 = slow.update(Q0, 0.1 * v, np.array([5.0]), np.array([10.0]))
    s1 = fast.update(Q0, v, np.array([5.0]), np.array([10.0]))
    assert not s0 & mc.Status.NORMAL_VELOCITY_LIMIT and s1 & mc.Status.NORMAL_VELOCITY_LIMIT
    np.testing.assert_allclose(fast.f_star - slow.f_star, -50.0 * (0.2 - 0.05), rtol=1e-9)


def test_lifecycle_set_up_errors():
    c = mc.Controller(ROBOT)
    c.add_point_contact("tip", "link6", P, N)
    c.add_line_contact("edge", "link6", P, N, [1, 0, 0])
    with pytest.raises(ValueError, match="contact 'tip': life cycle noise_variance must be finite and > 0"):
        c.set_contact_lifecycle("tip", noise_variance=-1.0)
    with pytest.raises(ValueError, match="loss_fraction must lie in"):
        c.set_contact_lifecycle("tip", loss_fraction=1.5)
    with pytest.raises(ValueError, match="unknown life-cycle parameter 'ramp'"):
        c.set_contact_lifecycle("tip", ramp=0.1)
    with pytest.raises(ValueError, match="contact 'edge': the life cycle is for point contacts only"):
        c.set_contact_lifecycle("edge")
    with pytest.raises(ValueError, match="has no life cycle"):
        c.approach("tip", 0.02)
    c.set_contact_lifecycle("tip")
    with pytest.raises(ValueError, match="approach speed must lie in"):
        c.approach("tip", 0.5)
    assert c.contact_lifecycle("tip").touch_threshold == pytest.approx(4.0 * np.sqrt(0.6))
    c.approach("tip", 0.02)  # a new life cycle starts free: refused on a contact that is not
    with pytest.raises(ValueError, match="contact 'tip' is approaching: change its life cycle while it is free"):
        c.set_contact_lifecycle("tip", loss_fraction=0.3)
    assert c.contact_phase("tip") == mc.ContactPhase.APPROACHING  # unchanged
    c.release("tip")


def test_the_other_contacts_barely_move_when_one_joins_or_leaves():
    """The table tip holds 10 N (force control from the start, no life cycle) while the board
    tip approaches, touches, loads to 10 N and releases: within 0.5 s of every phase change
    the table's true force stays within 0.5 N of 10 N (measured: 0.05 N)."""
    C = {"table": (np.array([0.10, 0, 0.165]), np.array([0, 0, -1.0])),
         "board": (np.array([0, -0.135, 0.03]), np.array([0, -1.0, 0]))}
    c = mc.Controller(ROBOT)
    for name, (p, n) in C.items():
        c.add_point_contact(name, "link6", p, n)
        # noise-free readings: the free contact reads exactly 0 N, which the stuck check would flag
        c.set_force_controller(name, 0, make_aob(design_aob(settling_time=0.23, ks=K, h=H), stuck_samples=0))
    c.add_orientation_task("tool", "link6", 100.0, 20.0)
    c.set_posture(Q0, 100.0, 20.0)
    c.set_contact_lifecycle("board", period=H, noise_variance=VAR)

    def row(q, v, name):
        p, n = C[name]
        J, pos, vel, _ = ROBOT.point_kinematics(q, v, "link6", p)
        return n @ J, n @ pos

    surface = {"table": row(Q0, np.zeros(6), "table")[1] - 10.0 / K,  # 10 N preload
               "board": row(Q0, np.zeros(6), "board")[1] + 0.005}

    def forces(q, v):
        return {n: K * max(0.0, row(q, v, n)[1] - surface[n]) for n in C}

    q, v = Q0.copy(), np.zeros(6)
    table, phases = [], []
    for k in range(int(2.6 / H)):
        if k == 250:
            c.approach("board", 0.02)
        if k == 1000:
            c.release("board")
        f = forces(q, v)
        assert c.update(q, v, np.array([f["table"], f["board"]]), np.array([10.0, 10.0])) == 0
        tau = c.tau.copy()
        table.append(f["table"])
        phases.append(c.contact_phase("board"))
        for _ in range(SUB):
            f = forces(q, v)
            ext = sum(row(q, v, n)[0] * f[n] for n in C)
            v = v + (H / SUB) * pin.aba(MODEL, DATA, q, v, tau - ext)
            q = q + (H / SUB) * v
    table = np.array(table)
    changes = [k for k in range(1, len(phases)) if phases[k] != phases[k - 1]]
    assert [phases[k] for k in changes] == [Ph.APPROACHING, Ph.TOUCHING, Ph.LOADED, Ph.RELEASING, Ph.FREE]
    for k in changes:
        assert np.abs(table[k:k + 250] - 10.0).max() < 0.5


def test_a_command_step_is_not_a_loss_but_a_vanished_force_is():
    """Loaded at 5 N, the command steps to 15 N: the force needs the loop's own time to follow,
    so the loss test reads the command low-passed over ramp_time / 4 (a contact carrying 5 N is
    not 'far below' a command it has had no time to reach: with the command itself, 5 < 0.4 x 15
    would declare it lost at once); when the surface then vanishes, the contact is lost within
    2 servo periods."""
    c = controller(loss_fraction=0.4)
    loop = Loop(c)
    c.approach("tip", 0.02)
    loop.run(1.0, cmd=5.0)
    assert c.contact_phase("tip") == Ph.LOADED and abs(loop.series("f")[-1] - 5.0) < 0.3
    loop.run(0.6, cmd=15.0)
    assert not any(e["phase"] == Ph.LOST for e in loop.log)
    assert abs(loop.series("f")[-1] - 15.0) < 0.3
    n0 = len(loop.log)
    loop.surface = None
    loop.run(0.02, cmd=15.0)
    ph = loop.series("phase")[n0:]
    assert ph[1] == Ph.LOST or ph[0] == Ph.LOST


def _loaded(cmd=5.0, noise=VAR, seed=0, **life):
    c = controller(**life)
    loop = Loop(c, noise=noise, seed=seed)
    c.approach("tip", 0.02)
    loop.run(1.0, cmd=cmd)
    assert c.contact_phase("tip") == Ph.LOADED
    return c, loop


def _loss_delay(loop, k0):
    """Periods from the force vanishing (before cycle k0) to the loss."""
    return int(np.argmax(loop.series("phase")[k0:] == Ph.LOST)) + 1


def test_fast_loss_declares_a_vanished_small_force_within_two_periods():
    """At 5 N with loss_fraction 0.1 the slow level (0.5 N) lies within the noise of the mean of two
    readings (sigma 0.55 N): a vanished force took 2-5 periods. The fast test (the mean of two readings
    below min(0.5 y_slow, y_slow - k sigma), or the reading alone below min(0.5 y_slow, y_slow - sqrt(2) k
    sigma), y_slow the 5-period low-pass, not moving away) takes at most 2 (the goal: 4 ms), 1.45 on
    average over 20 noise seeds (README; 1.8 with the mean of two alone); with it off, more."""
    fast, slow = [], []
    for seed in range(20):
        for frac, out in ((0.5, fast), (0.0, slow)):
            c, loop = _loaded(seed=seed, loss_fraction=0.1, fast_loss_fraction=frac)
            k0 = len(loop.log)
            loop.surface = None
            loop.run(0.03, cmd=5.0)
            out.append(_loss_delay(loop, k0))
    assert max(fast) <= 2 and np.mean(fast) <= 1.6, fast
    assert np.mean(slow) > np.mean(fast) + 0.5, (slow, fast)


def test_no_false_fast_loss_in_noise_steps_and_a_push():
    """Loaded at 5 N under 0.6 N^2 noise: 10 s of holding, a commanded 15 -> 5 N step down (the link moves
    away while the force falls) and a surface advancing 4 mm at 0.1 m/s (it pushes the tip away faster
    than loss_speed while the force exceeds the command: pushed, not lost) never declare a loss."""
    for seed in range(3):
        c, loop = _loaded(seed=seed, loss_fraction=0.1)
        loop.run(10.0 / 3, cmd=5.0)
        loop.run(0.6, cmd=15.0)
        loop.run(0.6, cmd=5.0)
        assert not any(e["phase"] == Ph.LOST for e in loop.log), seed
    c, loop = _loaded(seed=7, loss_fraction=0.1)
    k0 = len(loop.log)
    for _ in range(20):
        loop.surface -= 0.1 * H
        loop.step(5.0)
    loop.run(0.2, cmd=5.0)
    vn, f = loop.series("vn")[k0:], loop.series("f")[k0:]
    assert np.any((vn < -c.contact_lifecycle("tip").loss_speed) & (f > 5.0))  # pushed away, harder than commanded
    assert not any(e["phase"] == Ph.LOST for e in loop.log[k0:])
    # one absurd sample (1e160 N, finite) must not make the next, normal readings a fall (y_slow rises by
    # at most k sigma a cycle)
    c, loop = _loaded(seed=8, loss_fraction=0.1)
    for y in (1e160, None, None, None, None):
        if y is None:
            loop.step(5.0)
        else:
            c.update(loop.q, loop.v, np.array([y]), np.array([5.0]))
    assert c.contact_phase("tip") == Ph.LOADED


def test_the_life_cycle_reapproaches_a_held_loss_by_itself():
    """reapproach_speed > 0: lost, held for hold_time (the link still), then approaching at that speed
    without an approach() call; the surface back 3 mm ahead: made and loaded again. Off (0): it stays
    lost. A failed hold still enters the safe stop instead."""
    c, loop = _loaded(cmd=10.0, noise=0.0, reapproach_speed=0.02)
    k0 = len(loop.log)
    loop.surface = None
    loop.run(0.3, cmd=10.0)
    ph = loop.series("phase")[k0:]
    lost = np.where(ph == Ph.LOST)[0]
    assert lost.size and ph[lost[-1] + 1] == Ph.APPROACHING
    assert (lost[-1] + 1 - lost[0]) * H == pytest.approx(c.contact_lifecycle("tip").hold_time, abs=H + 1e-9)
    loop.surface = normal_row(loop.q, loop.v)[1] + 0.003
    loop.run(1.0, cmd=10.0)
    assert c.contact_phase("tip") == Ph.LOADED and abs(loop.log[-1]["f"] - 10.0) < 0.3
    off, loop = _loaded(cmd=10.0, noise=0.0)
    loop.surface = None
    loop.run(0.5, cmd=10.0)
    assert off.contact_phase("tip") == Ph.LOST
    c, loop = _loaded(cmd=10.0, noise=0.0, reapproach_speed=0.02)
    loop.surface, loop.push = None, -60.0
    loop.run(0.4, cmd=10.0)
    assert c.safe_stop and c.safe_stop_reason == ["hold_failed"]
    with pytest.raises(ValueError, match="reapproach_speed must not exceed max_approach_speed"):
        c.set_contact_lifecycle("tip", reapproach_speed=0.5)
    with pytest.raises(ValueError, match="fast_loss_fraction must lie in"):
        c.set_contact_lifecycle("tip", fast_loss_fraction=1.0)


def test_an_approach_that_finds_no_surface_times_out_into_the_safe_stop():
    """approach_timeout 0.3 s, the surface 5 cm away at 2 cm/s: no touch by then, so the controller enters
    its safe stop ("approach_failed") in the cycle the timeout ends; without a timeout it keeps approaching."""
    c = controller(approach_timeout=0.3)
    loop = Loop(c, gap=0.05)
    c.approach("tip", 0.02)
    loop.run(0.5)
    stop = loop.series("status") & mc.Status.SAFE_STOP
    k = int(np.argmax(stop != 0))
    assert stop[k] and k * H == pytest.approx(0.3, abs=H + 1e-9)
    assert c.safe_stop and c.safe_stop_reason == ["approach_failed"]
    assert all(e["phase"] == Ph.APPROACHING for e in loop.log)
    c = controller()
    loop = Loop(c, gap=0.05)
    c.approach("tip", 0.02)
    loop.run(0.5)
    assert not c.safe_stop and c.contact_phase("tip") == Ph.APPROACHING


@pytest.mark.parametrize("share", [0.0, 0.5, 1.0])
def test_a_recontacts_ramp_starts_at_the_share_of_the_approach_speed(share):
    """A re-contact's ramp starts at v_n / approach speed at the touch (clamped to [0, 1]): a link that
    still moves at the commanded approach speed hits the surface and needs the row's full braking (the
    fault campaign's 5 cm/s re-approaches: at share 0 the weaker braking moved their end states), a
    surface that came back onto a link held at rest gets the ramp from 0 (lose_contact's board). The same
    readings and state drive a controller without the ramp: f^* = share x its f^* at the touch; at share 1
    the two stay equal."""
    on, off = controller(recontact_ramp_time=0.2), controller(recontact_ramp_time=0.0)
    q, v = Q0.copy(), np.zeros(6)
    fd = np.array([10.0])
    rng = np.random.default_rng(5)

    def cycle(level, vel=v):
        y = np.array([level + 0.05 * rng.standard_normal()])
        on.update(q, vel, y, fd), off.update(q, vel, y, fd)
        assert on.contact_phase("tip") == off.contact_phase("tip")
        fa, fb = on.f_star, off.f_star  # empty while not in the contact space
        return on.contact_phase("tip"), fa[0] if fa.size else None, fb[0] if fb.size else None

    for c in (on, off):
        c.approach("tip", 0.02)
    for level in [8.0] * 201 + [0.0] * 11:
        cycle(level)
    assert on.contact_phase("tip") == Ph.LOST
    for c in (on, off):
        c.approach("tip", 0.02)
    J = normal_row(q, v)[0]
    v_touch = J / (J @ J) * (share * 0.02)  # v_n = share x the approach speed
    ph, a, b = cycle(8.0, v_touch)
    assert ph == Ph.TOUCHING and abs(b) > 0
    assert a == pytest.approx(share * b, abs=1e-12)
    ph, a, b = cycle(8.0)  # loaded: ramping on from the share (at share 1: no ramp at all, the same law)
    assert ph == Ph.LOADED
    if share == 1.0:
        assert a == b
    else:
        assert abs(a) < abs(b)
    # the share applied, cycle by cycle: a0 + (1 - a0) min(t / recontact_ramp_time, 1), t = k periods after the
    # touch (contact_command_share); without the ramp always 1
    for k in range(1, 111):
        if k > 1:
            cycle(8.0)
        want = share + (1.0 - share) * min(k * 0.002 / 0.2, 1.0)
        assert on.contact_command_share("tip") == pytest.approx(want, abs=1e-12), k
        assert off.contact_command_share("tip") == 1.0
    assert on.contact_phase("tip") == Ph.LOADED


def test_a_recontact_after_a_loss_ramps_its_command_in():
    """recontact_ramp_time (contact_lifecycle.hpp, the re-contact note): after a loss, the re-made row
    applies f^* x min(t / recontact_ramp_time, 1) from the touch, 0 in the touching cycle; the first touch
    and a touch after a release keep f^* in full. The same readings drive a controller with it off."""
    on, off = controller(), controller(recontact_ramp_time=0.0)
    assert on.contact_lifecycle("tip").recontact_ramp_time == 0.2  # the default
    q, v = Q0.copy(), np.zeros(6)
    fd = np.array([10.0])
    rng = np.random.default_rng(3)

    def cycle(level):  # a little noise: a constant reading is flagged stuck (and ends in the safe stop)
        y = np.array([level + 0.05 * rng.standard_normal()])
        on.update(q, v, y, fd), off.update(q, v, y, fd)
        assert on.contact_phase("tip") == off.contact_phase("tip")
        return on.contact_phase("tip"), on.f_star.copy(), off.f_star.copy()

    def touch():
        for c in (on, off):
            c.approach("tip", 0.02)
        ph, a, b = cycle(8.0)
        assert ph == Ph.TOUCHING
        return a, b

    a, b = touch()  # the first touch: the same command
    np.testing.assert_array_equal(a, b)
    assert abs(b[0]) > 0
    for _ in range(200):
        ph, a, b = cycle(8.0)
        np.testing.assert_array_equal(a, b)
    ph, a, b = cycle(0.0)  # the force vanished
    assert ph == Ph.LOST
    for _ in range(10):
        cycle(0.0)
    a, b = touch()  # the re-contact: nothing applied in the touching cycle
    assert a[0] == 0.0 and abs(b[0]) > 0
    ph, a, b = cycle(8.0)
    assert ph == Ph.LOADED and 0 < abs(a[0]) < abs(b[0])
    for _ in range(100):
        cycle(8.0)
    on.release("tip"), off.release("tip")
    for _ in range(200):
        ph, _a, _b = cycle(0.0)
        if ph == Ph.FREE:
            break
    assert ph == Ph.FREE
    # a release during the ramp keeps the share reached (the release ramps f_d down from there): no step in f^*
    ctl = controller(recontact_ramp_time=0.2)
    for level in [8.0] * 201 + [0.0] * 11:
        if level == 8.0 and ctl.contact_phase("tip") == Ph.FREE:
            ctl.approach("tip", 0.02)
        ctl.update(q, v, np.array([level + 0.05 * rng.standard_normal()]), fd)
    assert ctl.contact_phase("tip") == Ph.LOST
    ctl.approach("tip", 0.02)
    f = []
    for k in range(40):  # touch, 24 cycles loaded (share 0.12), released
        if k == 25:
            ctl.release("tip")
        ctl.update(q, v, np.array([8.0 + 0.05 * rng.standard_normal()]), fd)
        f.append((ctl.contact_phase("tip"), abs(ctl.f_star[0])))
    k_rel = next(k for k, (ph, _) in enumerate(f) if ph == Ph.RELEASING)
    assert f[k_rel - 1][0] == Ph.LOADED and 0 < f[k_rel - 1][1]
    assert f[k_rel][1] <= 1.5 * f[k_rel - 1][1], f[k_rel - 3:k_rel + 3]  # 3x with the share reset to 1 (measured)
    # a touch after a release is a first touch again, whatever the loss before it: f^* is applied in full
    on2 = controller(recontact_ramp_time=0.2)
    on.approach("tip", 0.02), on2.approach("tip", 0.02)
    on.update(q, v, np.array([8.0]), fd), on2.update(q, v, np.array([8.0]), fd)
    assert on.contact_phase("tip") == Ph.TOUCHING and abs(on.f_star[0]) > 0
    with pytest.raises(ValueError, match="contact 'tip': life cycle recontact_ramp_time must be finite and >= 0"):
        on.set_contact_lifecycle("tip", recontact_ramp_time=-0.1)


def _posture_track(c, loop, seconds, cmd=10.0):
    """Per cycle: the q update() got, the posture reference it used (after it) and the phase."""
    qs, ref, ph = [], [], []
    for _ in range(int(round(seconds / H))):
        qs.append(loop.q.copy())
        loop.step(cmd)
        ref.append(c.posture.copy())
        ph.append(c.contact_phase("tip"))
    return np.array(qs), np.array(ref), np.array(ph)


def test_the_posture_returns_along_a_smooth_step_after_a_release():
    """return_time T > 0: in the cycle the released row leaves, the controller's posture reference becomes the
    pose of that cycle and then follows q_from + w (q_p - q_from), w = 3 s^2 - 2 s^3, s = t / T, back to the
    reference it had (w = 0, 1/2, 1 at s = 0, 1/2, 1; 5/32 at 1/4: a smooth step, not a line); no step of the
    posture's PD by the whole offset. A loss starts no return; set_posture ends one (the caller's wins)."""
    T = 0.4  # 200 cycles: s = 1/4, 1/2, 1 fall on cycles
    c, loop = _loaded(cmd=10.0, noise=0.0, return_time=T)
    np.testing.assert_array_equal(c.posture, Q0)
    c.release("tip")
    qs, ref, ph = _posture_track(c, loop, 1.0)
    k = int(np.argmax(ph == Ph.FREE))  # the cycle the row left
    assert k > 0 and ph[k - 1] == Ph.RELEASING
    np.testing.assert_array_equal(ref[:k], np.tile(Q0, (k, 1)))  # releasing: the reference untouched
    q_from = qs[k]
    assert np.abs(q_from - Q0).max() > 1e-3  # the pose has moved off the reference: there is a return
    n = int(round(T / H))
    for j, w in ((0, 0.0), (n // 4, 5.0 / 32.0), (n // 2, 0.5), (n, 1.0)):
        np.testing.assert_allclose(ref[k + j], q_from + w * (Q0 - q_from), rtol=0, atol=1e-12, err_msg=str(j))
    np.testing.assert_array_equal(ref[k], q_from)
    np.testing.assert_allclose(ref[k + n:], np.tile(Q0, (len(ref) - k - n, 1)), rtol=0, atol=1e-12)
    # without return_time the reference stays the caller's throughout (the PD steps by the offset)
    c, loop = _loaded(cmd=10.0, noise=0.0)
    c.release("tip")
    _, ref, ph = _posture_track(c, loop, 1.0)
    assert ph[-1] == Ph.FREE and (ref == Q0).all()
    # set_posture during a return ends it
    c, loop = _loaded(cmd=10.0, noise=0.0, return_time=T)
    c.release("tip")
    _, ref, ph = _posture_track(c, loop, 0.3)
    assert ph[-1] == Ph.FREE and not (ref[-1] == Q0).all()
    q1 = Q0 + 0.01
    c.set_posture(q1, 100.0, 20.0)
    _, ref, _ = _posture_track(c, loop, 0.5)
    assert (ref == q1).all()
    # a loss is no release: no return
    c, loop = _loaded(cmd=10.0, noise=0.0, return_time=T)
    loop.surface = None
    _, ref, ph = _posture_track(c, loop, 0.5)
    assert (ph == Ph.LOST).any() and (ref == Q0).all()
    with pytest.raises(ValueError, match="return_time must be finite and >= 0"):
        c.set_contact_lifecycle("tip", return_time=-1.0)
    g1 = mc.load_robot("g1")  # a floating base: the joint-wise interpolation does not apply
    cf = mc.Controller(g1)
    cf.add_point_contact("hand", g1.link_names[-1], P, N)
    with pytest.raises(ValueError, match="contact 'hand': life cycle return_time needs a fixed base"):
        cf.set_contact_lifecycle("hand", return_time=1.0)
    cf.set_contact_lifecycle("hand", return_time=0.0)  # off: fine


def test_the_life_cycle_reapproaches_at_its_speed_the_cycle_after_the_hold():
    """reapproach_speed: the cycle that reaches hold_time judges the hold (still: passed), the next one
    approaches (lost for hold_time / h + 1 cycles, as an approach() between the two cycles), and the guarded
    row drives the link along the normal at reapproach_speed, not at the first approach's 2 cm/s."""
    c, loop = _loaded(cmd=10.0, noise=0.0, reapproach_speed=0.03)
    k0 = len(loop.log)
    loop.surface = None
    loop.run(0.6, cmd=10.0)
    ph = loop.series("phase")[k0:]
    lost = np.where(ph == Ph.LOST)[0]
    assert lost.size == int(round(c.contact_lifecycle("tip").hold_time / H)) + 1
    assert (ph[lost[-1] + 1:] == Ph.APPROACHING).all()
    vn = loop.series("vn")[k0:]
    assert abs(vn[-1] - 0.03) < 1e-3, vn[-1]
    assert not (loop.series("status")[k0:] & mc.Status.SAFE_STOP).any()
