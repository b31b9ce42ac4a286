"""`pushrec model urdf`: the VH's URDF, re-loaded by Pinocchio as the same model."""

from __future__ import annotations

import json

import pinocchio as pin
import pytest

from pushrec_cosim.cli import main
from pushrec_cosim.model.vh import build_vh, model_info


def test_the_urdf_loads_in_pinocchio_with_the_same_mass_and_dof(tmp_path, capsys):
    out = tmp_path / "sub" / "vh.urdf"
    assert main(["model", "urdf", "--out", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    info = model_info()
    assert printed["urdf"] == str(out) and printed["dof"] == info["dof"] == 45
    model = pin.buildModelFromUrdf(str(out), pin.JointModelFreeFlyer())
    assert model.nv == info["dof"] and model.nq == info["dof"] + 1
    assert pin.computeTotalMass(model) == pytest.approx(info["mass"], abs=1e-9)
    assert tuple(model.names[2:]) == build_vh().joint_names
    geom = pin.buildGeomFromUrdf(model, str(out), pin.GeometryType.VISUAL)
    assert geom.ngeoms > 10  # boxes, cylinders, spheres: no mesh file to find


@pytest.mark.parametrize("where", ["folder", "under_a_file"])
def test_a_bad_out_path_is_one_line_exit_2(tmp_path, capsys, where):
    (tmp_path / "f").write_text("x")
    out = tmp_path if where == "folder" else tmp_path / "f" / "vh.urdf"
    before = sorted(tmp_path.rglob("*"))
    assert main(["model", "urdf", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err
    assert sorted(tmp_path.rglob("*")) == before
