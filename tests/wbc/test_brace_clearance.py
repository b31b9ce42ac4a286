"""The brace clearance's rows (pushrec_cosim.wbc.brace_clearance): the body's distance to a
braced plane, its rate and its drift against finite differences."""

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.model.pinocchio_model import collision_geometry, load_pinocchio
from pushrec_cosim.model.posture import initial_configuration
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.wbc.brace_clearance import (
    BraceClearance,
    BraceClearanceParams,
    support_point_local,
)


@pytest.fixture(scope="module")
def vh_model():
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    return vh, model, collision_geometry(model, vh)


def _shape(model, geom, link):
    return next(o.geometry for o in geom.geometryObjects
                if model.frames[o.parentFrame].name == link)


def test_the_support_point_is_the_farthest_of_the_shape(vh_model):
    _, model, geom = vh_model
    rng = np.random.default_rng(0)
    box, cyl, sphere = (_shape(model, geom, k) for k in ("thorax", "right_upper_arm", "head"))
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
                       ) * np.asarray(box.halfSide)
    a = np.linspace(0.0, 2 * np.pi, 20001)
    rims = np.concatenate([np.c_[cyl.radius * np.cos(a), cyl.radius * np.sin(a),
                                 np.full(a.size, s * cyl.halfLength)] for s in (-1, 1)])
    for _ in range(50):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        assert u @ support_point_local(box, u) == pytest.approx((corners @ u).max(), abs=1e-12)
        assert u @ support_point_local(cyl, u) == pytest.approx((rims @ u).max(), abs=1e-8)
        assert support_point_local(sphere, u) == pytest.approx(sphere.radius * u, abs=1e-15)


def _head_distance(model, geom, q, P, n):
    """The head sphere's distance to the plane from Pinocchio's geometry placements."""
    data, gd = model.createData(), pin.GeometryData(geom)
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, geom, gd)
    k = next(i for i, o in enumerate(geom.geometryObjects)
             if model.frames[o.parentFrame].name == "head")
    return float(n @ (gd.oMg[k].translation - P)) - geom.geometryObjects[k].geometry.radius


def test_the_row_is_the_head_distance_its_rate_and_drift(vh_model):
    vh, model, geom = vh_model
    q = initial_configuration(vh, "standing", None).copy()
    n = np.array([-1.0, 0.0, 0.0])              # a wall to the right, normal out of it
    params = BraceClearanceParams()
    brace = BraceClearance(model, geom, params)
    P = np.array([0.08 - _head_distance(model, geom, q, np.zeros(3), n), 0.0, 0.9])
    rng = np.random.default_rng(1)
    v = np.zeros(model.nv)
    v[:6] = rng.normal(size=6) * 0.5
    v[6:] = rng.normal(size=model.nv - 6)
    dt = 0.01
    rows = brace.rows(q, v, dt, P, n)
    assert rows is not None and [p[0] for p in rows.pairs] == ["head"]
    d = rows.pairs[0][2]
    assert d == pytest.approx(0.08, abs=1e-12)
    # q(t) = q (+) v t is the motion at vdot = 0: d(t) = d + d' t + n.a0 t^2 / 2
    h = 1e-4
    dp, dm = (_head_distance(model, geom, pin.integrate(model, q, s * h * v), P, n)
              for s in (1.0, -1.0))
    rate = (dp - dm) / (2 * h)
    drift = (dp - 2 * d + dm) / h**2
    assert rows.J[0] @ v == pytest.approx(rate, rel=1e-6, abs=1e-9)
    a_min = (-(d - params.safety_m) / params.time_s - rate) / dt - drift
    assert rows.a_min[0] == pytest.approx(a_min, rel=1e-4)
    # beyond the influence distance: no row
    far = P + (params.influence_m - 0.08 + 0.01) * -n
    assert brace.rows(q, v * 0.0, dt, far, n) is None
