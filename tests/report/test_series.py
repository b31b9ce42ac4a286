"""Numerics of the report's derived series (pushrec_cosim.report.series)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from report.runfns import WALL_NORMAL, palm_on_wall_frame

from pushrec_cosim.recovery import columns as C
from pushrec_cosim.report import series as S

SLOPE_NORMAL = np.array([0.0, -0.5, np.sqrt(3.0) / 2.0])  # Env2's 30 deg plane


def test_normal_force_along_slope_normal_is_the_projection():
    rng = np.random.default_rng(0)
    f = rng.normal(size=(50, 3)) * 300.0
    fn, ft = S.normal_and_tangential(f, SLOPE_NORMAL)
    np.testing.assert_allclose(fn, f @ SLOPE_NORMAL, atol=1e-9)
    # the tangential part is what is left, and the two rebuild |f|
    np.testing.assert_allclose(fn ** 2 + ft ** 2, np.sum(f ** 2, axis=1), rtol=1e-12)
    # a purely vertical load on the slope is not all normal: 0.87 of it is
    fn_v, ft_v = S.normal_and_tangential(np.array([[0.0, 0.0, 700.0]]), SLOPE_NORMAL)
    assert fn_v[0] == pytest.approx(700.0 * np.cos(np.radians(30.0)))
    assert ft_v[0] == pytest.approx(700.0 * np.sin(np.radians(30.0)))


def _in_cone(rng, mu, share, normal=SLOPE_NORMAL, n=40):
    """Forces against ``normal`` whose tangential part is ``share`` of mu f_n."""
    t1 = np.cross(normal, [0.3, 0.4, 0.5])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(normal, t1)
    fn = rng.uniform(50.0, 800.0, size=n)
    ang = rng.uniform(0, 2 * np.pi, size=n)
    ft = share * mu * fn
    return (fn[:, None] * normal + (ft * np.cos(ang))[:, None] * t1
            + (ft * np.sin(ang))[:, None] * t2)


@pytest.mark.parametrize("share", [0.0, 0.3, 0.999])
def test_friction_use_inside_the_cone_is_at_most_one(share):
    f = _in_cone(np.random.default_rng(1), 0.8, share)
    use = S.friction_use(*S.normal_and_tangential(f, SLOPE_NORMAL), 0.8)
    assert np.all(use <= 1.0)
    np.testing.assert_allclose(use, share, atol=1e-9)


def test_friction_use_outside_the_cone_exceeds_one_and_unloaded_is_nan():
    f = _in_cone(np.random.default_rng(2), 0.8, 1.2)
    use = S.friction_use(*S.normal_and_tangential(f, SLOPE_NORMAL), 0.8)
    assert np.all(use > 1.0)
    assert np.isnan(S.friction_use(np.array([S.LOADED_N / 2]), np.array([1.0]), 0.8)[0])


def test_cop_of_a_point_force_is_where_it_acts():
    rng = np.random.default_rng(3)
    p = np.column_stack([rng.uniform(-0.04, 0.04, 20), rng.uniform(-0.05, 0.17, 20),
                         np.zeros(20)])
    f = np.column_stack([rng.normal(size=(20, 2)) * 50.0, rng.uniform(100, 900, 20)])
    m = np.cross(p, f)  # the moment of f acting at p, about the sole origin
    np.testing.assert_allclose(S.cop_local(f, m), p[:, :2], atol=1e-12)


def _frames(n=12, seed=4):
    """Time series with random smooth q, v = dq/dt consistent (Pinocchio's integrate)."""
    import pinocchio as pin

    from pushrec_cosim.report.geometry import _vh_model

    vh, model, _ = _vh_model()
    rng = np.random.default_rng(seed)
    dt = 1e-4
    q0 = pin.neutral(model)
    q0[:3] = vh.standing_base_position_m
    q0[7:] = rng.uniform(-0.3, 0.3, model.nq - 7)
    v = rng.normal(size=model.nv) * 0.5
    qs = [pin.integrate(model, q0, v * dt * k) for k in range(n)]
    t = dt * np.arange(n)
    cols = {C.T: t}
    cols.update({c: [q[i] for q in qs] for i, c in enumerate(C.q_names(vh.joint_names))})
    cols.update({c: np.full(n, v[i]) for i, c in enumerate(C.v_names(vh.joint_names))})
    return pd.DataFrame(cols), vh, model


def test_linear_momentum_is_mass_times_the_com_finite_difference():
    ts, vh, model = _frames()
    s = S.run_series(ts)
    mass = sum(i.mass for i in model.inertias)
    com = s.com_from_q_m
    dt = np.diff(s.t)
    fd = mass * np.diff(com, axis=0) / dt[:, None]
    mid = 0.5 * (s.momentum_linear_Ns[1:] + s.momentum_linear_Ns[:-1])
    assert np.abs(mid).max() > 1.0  # the test is not on a body at rest
    np.testing.assert_allclose(fd, mid, atol=1e-3 * np.abs(mid).max())


def test_angular_momentum_of_a_rigid_rotation_is_inertia_times_rate():
    """Joints locked, the base spinning at omega (world): L = I_com omega."""
    import pinocchio as pin

    from pushrec_cosim.report.geometry import _vh_model

    vh, model, data = _vh_model()
    q = pin.neutral(model)
    q[:3] = vh.standing_base_position_m
    omega = np.array([0.3, -0.7, 0.2])
    v = np.zeros(model.nv)
    v[3:6] = omega  # base frame = world at the neutral orientation
    cols = {C.T: [0.0, 0.01]}
    cols.update({c: [q[i]] * 2 for i, c in enumerate(C.q_names(vh.joint_names))})
    cols.update({c: [v[i]] * 2 for i, c in enumerate(C.v_names(vh.joint_names))})
    s = S.run_series(pd.DataFrame(cols))
    pin.ccrba(model, data, q, np.zeros(model.nv))
    inertia_com = data.Ig.inertia
    np.testing.assert_allclose(s.momentum_angular_Nms[0], inertia_com @ omega, atol=1e-9)
    mass = sum(i.mass for i in model.inertias)
    np.testing.assert_allclose(s.momentum_linear_Ns[0],
                               mass * np.cross(omega, s.com_from_q_m[0] - q[:3]), atol=1e-9)


def test_a_sole_on_the_slope_gets_the_slope_normal_and_its_friction():
    """The VH moved so that its soles lie on Env2's slope: a vertical load of F is a
    normal force F cos 30 deg there (not F), and on the ground it is F."""
    import pinocchio as pin

    from pushrec_cosim.model.environment import load_environment
    from pushrec_cosim.report.geometry import _vh_model

    vh, model, data = _vh_model()
    env = load_environment("env2")
    y0 = 1.0
    z0 = (y0 - 0.5) * np.tan(np.radians(30.0))
    q_ground = pin.neutral(model)
    q_ground[:3] = vh.standing_base_position_m
    q_ground[3:7] = vh.standing_base_quaternion_xyzw
    q_slope = q_ground.copy()
    q_slope[:3] += [0.0, y0, z0]
    F = 400.0
    cols = {C.T: [0.0, 0.01]}
    cols.update({c: [a, b] for c, a, b in zip(C.q_names(vh.joint_names), q_ground, q_slope,
                                               strict=True)})
    cols.update({c: [0.0, 0.0] for c in C.v_names(vh.joint_names)})
    for limb in ("left_foot", "right_foot"):
        cols.update({c: [0.0, 0.0] for c in C.wrench(limb)})
        cols[C.vec("force", limb)[2]] = [F, F]
        cols[C.contact(limb)] = [1.0, 1.0]
    s = S.run_series(pd.DataFrame(cols), env)
    for limb in ("left_foot", "right_foot"):
        c = s.contacts[limb]
        assert c.surface == ["ground", "slope"]
        np.testing.assert_allclose(c.normal_force_N, [F, F * np.cos(np.radians(30.0))])
        np.testing.assert_allclose(c.friction_use, [0.0, np.tan(np.radians(30.0)) / 0.8])


def test_most_loaded_joints_are_ranked_by_their_share_of_the_limit():
    names = ["a", "b", "c"]
    effort = np.array([100.0, 10.0, 50.0])
    ts = pd.DataFrame({C.T: [0.0, 1.0], **{C.name(f"tau.{j}"): [0.0, tau]
                                          for j, tau in zip(names, (60.0, -9.0, 10.0),
                                                            strict=True)}})
    got = S.most_loaded_joints(ts, names, effort, n=2)
    assert [j.name for j in got] == ["b", "a"]
    assert got[0].peak_ratio == pytest.approx(0.9)
    assert got[0].speed_rad_s is None


def _palm_on_env3_wall(forces):
    """The right palm on env3's wall, one sample per force (N, 3), always touching."""
    n = len(forces)
    return palm_on_wall_frame(0.01 * np.arange(n), forces, np.ones(n))




@pytest.mark.parametrize("share", [0.0, 0.5, 0.999])
def test_a_hand_on_the_wall_gets_the_wall_normal_and_its_friction(share):
    """A hand is a contact like a sole: its force along the wall's normal is the
    projection, its friction use |f_t| / (mu f_n) with the wall's mu is <= 1 in the cone."""
    from pushrec_cosim.model.environment import load_environment

    env = load_environment("env3")
    mu = next(p.mu for p in env.contact_patches() if p.name == "wall.front")
    f = _in_cone(np.random.default_rng(5), mu, share, WALL_NORMAL, n=8)
    s = S.run_series(_palm_on_env3_wall(f), env)
    assert set(s.contacts) == {"right_hand"}  # the left hand never touched
    c = s.contacts["right_hand"]
    assert set(c.surface) == {"wall.front"}
    np.testing.assert_allclose(c.normal_force_N, f @ WALL_NORMAL, atol=1e-9)
    np.testing.assert_allclose(c.mu, mu)
    assert np.all(c.friction_use <= 1.0)
    np.testing.assert_allclose(c.friction_use, share, atol=1e-9)
    assert c.outline_m.shape == (4, 2)  # the palm's rectangle, not the sole's


def test_a_hand_slipping_on_the_wall_uses_more_than_its_cone():
    from pushrec_cosim.model.environment import load_environment

    env = load_environment("env3")
    mu = next(p.mu for p in env.contact_patches() if p.name == "wall.front")
    f = _in_cone(np.random.default_rng(6), mu, 1.3, WALL_NORMAL, n=4)
    c = S.run_series(_palm_on_env3_wall(f), env).contacts["right_hand"]
    assert np.all(c.friction_use > 1.0)
