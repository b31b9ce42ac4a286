"""Column names of a run's time series: quantity, joint or axis, unit."""

import numpy as np
import pandas as pd
import pytest

from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.recovery import columns as C


def test_names_split_into_label_and_unit():
    assert C.name("q.left_knee") == "q.left_knee [rad]"
    assert C.name("tau.right_hip_flexion") == "tau.right_hip_flexion [N.m]"
    assert C.split("moment.left_foot.z [N.m]") == ("moment.left_foot.z", "N.m")
    assert C.split("qp_flags") == ("qp_flags", None)
    assert C.COM == ["com.x [m]", "com.y [m]", "com.z [m]"]
    assert C.units_of(["com.x [m]", "key", "v.base.wx [rad/s]"]) == \
        {"com.x [m]": "m", "v.base.wx [rad/s]": "rad/s"}


def test_q_and_v_blocks_are_pinocchios_vectors():
    vh = build_vh()
    q, v = C.q_names(vh.joint_names), C.v_names(vh.joint_names)
    assert len(q) == 7 + vh.n_joints == 46 and len(v) == 6 + vh.n_joints == 45
    assert q[7 + vh.joint_index("left_knee")] == "q.left_knee [rad]"
    assert v[:6] == ["v.base.vx [m/s]", "v.base.vy [m/s]", "v.base.vz [m/s]",
                     "v.base.wx [rad/s]", "v.base.wy [rad/s]", "v.base.wz [rad/s]"]
    assert C.joint_names_of([*q, *v], "q") == list(vh.joint_names)
    assert C.limbs_of(C.run_columns(vh.joint_names, ("left_foot", "right_foot"), 39)) == \
        ["left_foot", "right_foot"]


def test_a_format_3_frame_is_read_under_the_new_names():
    vh = build_vh()
    n = vh.n_joints
    legacy = {"t": [0.0, 0.01], **{f"q_{i}": [float(i)] * 2 for i in range(7 + n)},
              **{f"v_{i}": [0.5 * i] * 2 for i in range(6 + n)},
              **{f"com_{a}": [1.0] * 2 for a in "xyz"},
              **{f"com_v{a}": [2.0] * 2 for a in "xyz"}, "e_kcom": [3.0] * 2,
              "e_kint": [4.0] * 2, "left_foot_fz": [400.0] * 2, "left_foot_tx": [1.0] * 2,
              "left_foot_contact": [1.0] * 2, **{f"tau_{i}": [-float(i)] * 2 for i in range(n)},
              "qp_flags": [0.0] * 2}
    legacy.update({f"left_foot_{k}": [0.0] * 2 for k in ("fx", "fy", "ty", "tz")})
    new = C.upgrade_legacy(pd.DataFrame(legacy), vh.joint_names)
    k = vh.joint_index("left_knee")
    assert new["q.left_knee [rad]"].iloc[0] == 7 + k
    assert new["v.left_knee [rad/s]"].iloc[0] == pytest.approx(0.5 * (6 + k))
    assert new["tau.left_knee [N.m]"].iloc[0] == -k
    assert new["force.left_foot.z [N]"].iloc[0] == 400.0
    assert new["moment.left_foot.x [N.m]"].iloc[0] == 1.0
    assert new["contact.left_foot [-]"].iloc[0] == 1.0
    assert np.all(new[C.COM_VEL].to_numpy() == 2.0)
    assert not [c for c in new.columns if C.split(c)[1] is None]
    assert C.upgrade_legacy(new, vh.joint_names) is new
