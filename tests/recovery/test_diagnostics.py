"""Per-run diagnostics on a constructed time series: each figure where it was put."""

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest

from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.posture import initial_configuration
from pushrec_cosim.model.vh import build_vh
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
        row = {"t": 0.01 * k, **{f"q_{i}": q[i] for i in range(model.nq)},
               **{f"v_{i}": 0.0 for i in range(model.nv)}, "qp_flags": 0}
        for lb in LIMBS:
            R = data.oMf[model.getFrameId(vh.sole_frames[lb])].rotation
            f = R @ np.array([0.0, 0.0, 400.0])
            y_mid = 0.5 * (bg.SOLE_TOE_M - bg.SOLE_HEEL_M)  # the sole's centre, y
            tq = R @ np.array([y_mid * 400.0, 0.0, 0.0])
            row.update({f"{lb}_f{c}": f[i] for i, c in enumerate("xyz")})
            row.update({f"{lb}_t{c}": tq[i] for i, c in enumerate("xyz")})
            row[f"{lb}_contact"] = 1.0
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
    frame.loc[1, f"v_{6 + j}"] = -7.5                    # peak joint speed at t = 0.01 s
    frame.loc[2, f"q_{7 + j}"] = vh.upper_rad[j]         # at its limit at t = 0.02 s
    R = data.oMf[model.getFrameId(vh.sole_frames["left_foot"])].rotation
    toe = bg.SOLE_TOE_M - 0.002                          # COP 2 mm from the toe at 0.03 s
    tq = R @ np.array([toe * 400.0, 0.0, 0.0])
    for i, c in enumerate("xyz"):
        frame.loc[3, f"left_foot_t{c}"] = tq[i]
    frame.loc[4, "qp_flags"] = QP_FLAGS["relaxed"] | QP_FLAGS["cop_margin_N"]
    d = diagnose(frame, vh, LIMBS)
    assert (d["peak_joint_speed_rad_s"], d["peak_joint_speed_joint"],
            d["peak_joint_speed_t_s"]) == (7.5, "right_knee", 0.01)
    assert {"joint": "right_knee", "t_s": 0.02} in d["joint_limit_hits"]
    assert (d["cop_edge_t_s"], d["cop_edge_limb"]) == (0.03, "left_foot")
    assert (d["first_qp_relaxation_t_s"], d["first_qp_relaxation"]) == (0.04, ["cop_margin_N"])
    assert d["relaxed_steps"] == 1


def test_the_log_frame_has_the_columns_diagnose_reads():
    log = RunLog(LIMBS)
    assert "qp_flags" in log._names(46, 45, 39)
