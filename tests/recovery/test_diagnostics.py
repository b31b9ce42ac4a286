"""Per-run diagnostics on a constructed time series: each figure where it was put."""

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest

from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.posture import initial_configuration
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.recovery.diagnostics import diagnose
from pushrec_cosim.recovery.log import RunLog
from pushrec_cosim.recovery.roles import QP_FLAGS

LIMBS = ("left_foot", "right_foot")


def _frame(n=5):
    """A standing VH, both soles loaded with 400 N at their centres (sole-normal forces)."""
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    data = model.createData()
    q = initial_configuration(vh)
    pin.framesForwardKinematics(model, data, q)
    rows = []
    for k in range(n):
        row = {C.T: 0.01 * k, **dict(zip(C.q_names(vh.joint_names), q, strict=True)),
               **{c: 0.0 for c in C.v_names(vh.joint_names)}, C.QP_FLAGS: 0}
        for lb in LIMBS:
            R = data.oMf[model.getFrameId(vh.sole_frames[lb])].rotation
            f = R @ np.array([0.0, 0.0, 400.0])
            y_mid = 0.5 * (bg.SOLE_TOE_M - bg.SOLE_HEEL_M)  # the sole's centre, y
            tq = R @ np.array([y_mid * 400.0, 0.0, 0.0])
            row.update(zip(C.wrench(lb), [*f, *tq], strict=True))
            row[C.contact(lb)] = 1.0
        rows.append(row)
    return vh, model, data, pd.DataFrame(rows)


def test_a_quiet_run_has_nothing_to_report():
    vh, *_, frame = _frame()
    d = diagnose(frame, vh, LIMBS)
    assert d["peak_joint_speed_rad_s"] == 0.0
    assert d["peak_sole_force_N"] == pytest.approx(400.0)
    assert d["cop_edge_t_s"] is None and d["max_sole_tilt_deg"] == 0.0
    assert d["relaxed_steps"] == 0 and d["first_qp_relaxation"] is None


def test_speed_edge_tilt_limit_and_relaxation_are_found_where_put():
    vh, model, data, frame = _frame()
    j = vh.joint_names.index("right_knee")
    frame.loc[1, "v.right_knee [rad/s]"] = -7.5  # peak joint speed at t = 0.01 s
    frame.loc[2, "q.right_knee [rad]"] = vh.upper_rad[j]  # at its limit at t = 0.02 s
    R = data.oMf[model.getFrameId(vh.sole_frames["left_foot"])].rotation
    toe = bg.SOLE_TOE_M - 0.002                          # COP 2 mm from the toe at 0.03 s
    tq = R @ np.array([toe * 400.0, 0.0, 0.0])
    for i, c in enumerate("xyz"):
        frame.loc[3, f"moment.left_foot.{c} [N.m]"] = tq[i]
    frame.loc[4, C.QP_FLAGS] = QP_FLAGS["relaxed"] | QP_FLAGS["cop_margin_N"]
    d = diagnose(frame, vh, LIMBS)
    assert (d["peak_joint_speed_rad_s"], d["peak_joint_speed_joint"],
            d["peak_joint_speed_t_s"]) == (7.5, "right_knee", 0.01)
    assert {"joint": "right_knee", "t_s": 0.02} in d["joint_limit_hits"]
    assert (d["cop_edge_t_s"], d["cop_edge_limb"]) == (0.03, "left_foot")
    assert (d["first_qp_relaxation_t_s"], d["first_qp_relaxation"]) == (0.04, ["cop_margin_N"])
    assert d["relaxed_steps"] == 1


def test_the_log_frame_has_the_columns_diagnose_reads():
    log = RunLog(LIMBS)
    names = log._names(46, 45, 39)
    assert C.QP_FLAGS in names and "q.left_knee [rad]" in names
    assert names[:8] == ["t [s]", "q.base.x [m]", "q.base.y [m]", "q.base.z [m]",
                         "q.base.qx [-]", "q.base.qy [-]", "q.base.qz [-]", "q.base.qw [-]"]
    assert "force.left_foot.z [N]" in names and "contact.right_foot [-]" in names
    assert len(set(names)) == len(names) == 1 + 46 + 45 + 6 + 2 + 2 * 7 + 39 + 1
    with pytest.raises(ValueError, match="does not fit"):
        log._names(46, 45, 38)
