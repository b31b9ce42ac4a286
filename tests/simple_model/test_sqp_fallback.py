"""The support change NLP's solvers on the wall hand's candidate.

Without its height term a hand's cost is flat along the wall's height but for the 1e-6
regularisation of the wrenches: the plain SQP stops at its first iteration, and the
regularised SQP (``_SQP_CONVEX_OPTS``) must solve it without IPOPT, at IPOPT's point: the
same P within 0.1 mm and the same cost within 1e-5 m^2 (the regularisation's scale; both
are optimal within their tolerances on a nearly flat cost). With the height term
(``HAND_HEIGHT_WEIGHT``, towards the shoulder's height: the planner's default for a hand)
the optimum is unique: the SQP and IPOPT give the same P within 1e-6 m, at the height cap
(its axis point ``limb.max_rise_m`` above the shoulder).
"""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.bench.planner import HAND_CASE
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model import support_change_nlp as nlp
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.support_change import HAND_HEIGHT_WEIGHT


class _Failed:
    """A stand-in solver that reports no success (forces the next fallback)."""

    def __call__(self, **kwargs):
        return {"x": kwargs["x0"], "g": np.full(1, np.inf), "lam_g": 0, "lam_x": 0}

    def stats(self):
        return {"success": False}


def _hand_candidate(monkeypatch):
    """The arguments of the wall case's first right-hand candidate NLP (its height term last)."""
    calls = []
    real = nlp.solve_candidate

    def spy(*args, **kwargs):
        calls.append((args, kwargs))
        return real(*args, **kwargs)

    monkeypatch.setattr(nlp, "solve_candidate", spy)
    _, env, com, vel = HAND_CASE
    plan(load_environment(env), com, vel, limb="auto")
    monkeypatch.undo()
    return next(c for c in calls if c[0][1].name == "right_hand")


def _solvers(args):
    stance, contact = args[0], args[1]
    rows = tuple(len(c.constraints_world()[0]) for c in [*stance, contact])
    return nlp.build_nlp(rows[:-1], rows[-1], args[6], len(args[9]), args[7])


def _only_ipopt(monkeypatch, solvers):
    for name in ("sqp", "sqp_convex"):
        monkeypatch.setitem(solvers.__dict__, name, _Failed())


def test_the_regularised_sqp_solves_the_flat_hand_at_ipopts_point(monkeypatch):
    args, kwargs = _hand_candidate(monkeypatch)
    args = (*args[:-1], (0.0, 0.0))   # no height term: the cost is flat along the height
    solvers = _solvers(args)
    ipopt_calls = []
    for name in ("ipopt", "ipopt_warm"):
        real = getattr(solvers, name)
        monkeypatch.setitem(solvers.__dict__, name,
                            lambda real=real, **kw: ipopt_calls.append(1) or real(**kw))
    sqp = nlp.solve_candidate(*args, **kwargs)
    assert sqp is not None and not ipopt_calls
    monkeypatch.undo()
    _only_ipopt(monkeypatch, solvers)
    ref = nlp.solve_candidate(*args, **kwargs)   # IPOPT, as before the regularised SQP
    assert ref is not None
    assert np.max(np.abs(sqp[1] - ref[1])) <= 1e-4
    assert abs(sqp[0] - ref[0]) <= 1e-5


def test_with_the_height_term_every_solver_gives_the_cap(monkeypatch):
    args, kwargs = _hand_candidate(monkeypatch)
    weight, z_shoulder = args[-1]
    assert weight == HAND_HEIGHT_WEIGHT > 0.0
    from pushrec_cosim.model.hand import max_rise_m

    z_cap = z_shoulder + max_rise_m()   # on a wall the axis point is at P's height
    solvers = _solvers(args)
    sqp = nlp.solve_candidate(*args, **kwargs)
    _only_ipopt(monkeypatch, solvers)
    ref = nlp.solve_candidate(*args, **kwargs)
    assert sqp is not None and ref is not None
    assert np.max(np.abs(sqp[1] - ref[1])) <= 1e-6
    assert sqp[1][2] == pytest.approx(z_cap, abs=1e-6)
