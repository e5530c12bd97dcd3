"""The life cycle's release edges that the main sequence does not take (README's state diagram:
approaching --> free and lost --> free by release()), on the same true-dynamics loop as
test_core_lifecycle.py: the row is not in the contact space afterwards, no force is commanded,
and no loss or safe stop is reported by the release."""
import numpy as np

import multicontact as mc
from test_core_lifecycle import Loop, Ph, controller, normal_row


def test_release_while_approaching_goes_free():
    c = controller()
    loop = Loop(c, gap=0.01)
    c.approach("tip", 0.02)
    loop.run(0.2)
    assert c.contact_phase("tip") == Ph.APPROACHING and c.Jc.shape[0] == 0
    vn = abs(loop.series("vn")[-1])
    assert vn > 0.015  # moving toward the surface
    c.release("tip")
    assert c.contact_phase("tip") == Ph.FREE
    k0 = len(loop.log)
    loop.run(0.5)
    assert (loop.series("phase")[k0:] == Ph.FREE).all() and (loop.series("f")[k0:] == 0.0).all()
    assert (loop.series("rows")[k0:] == 0).all()
    assert abs(loop.series("vn")[-1]) < 0.2 * vn  # the guarded move stopped: the posture holds
    assert not any(e["status"] & (mc.Status.CONTACT_LOST | mc.Status.SAFE_STOP) for e in loop.log)


def test_release_when_lost_goes_free_and_can_approach_again():
    c = controller()
    loop = Loop(c)
    c.approach("tip", 0.02)
    loop.run(1.0)
    assert c.contact_phase("tip") == Ph.LOADED
    loop.surface = None
    loop.run(0.1)
    assert c.contact_phase("tip") == Ph.LOST
    c.release("tip")
    assert c.contact_phase("tip") == Ph.FREE
    k0 = len(loop.log)
    loop.run(0.3)
    ph = loop.series("phase")[k0:]
    assert (ph == Ph.FREE).all() and (loop.series("rows")[k0:] == 0).all()
    assert not any(e["status"] & (mc.Status.CONTACT_LOST | mc.Status.SAFE_STOP) for e in loop.log[k0:])
    # from free the contact can be made again
    loop.surface = normal_row(loop.q, loop.v)[1] + 0.004
    c.approach("tip", 0.02)
    loop.run(1.0)
    assert c.contact_phase("tip") == Ph.LOADED and abs(loop.log[-1]["f"] - 10.0) < 0.3
