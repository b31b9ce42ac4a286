"""The plan records what the planner computed with, and the report draws those records."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest
from helpers.paper import state_after_push
from helpers.polygons import assert_same_polygon

from pushrec_cosim.geometry.polygon import inset_rectangle
from pushrec_cosim.model.body_geometry import sole_rectangle_local
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model.contact import ContactSurface, table1_contacts
from pushrec_cosim.simple_model.landing_region import (
    landing_region,
    landing_region_from_record,
)
from pushrec_cosim.simple_model.static_region import solve_static_region
from pushrec_cosim.simple_model.support_change import default_limb
from pushrec_cosim.simple_model.timeline import TimelineConfig, plan_recovery

M = 79.0



@pytest.fixture(scope="module")
def table3():
    """Table III with the closed loop's kind of contacts: reduced soles, 55 % of mu."""
    env_name, com, vel = state_after_push(3)
    env = load_environment(env_name)
    sole = inset_rectangle(sole_rectangle_local(), 0.02)
    contacts = [dataclasses.replace(c, vertices_local=sole, mu=0.55 * c.mu)
                for c in table1_contacts(M)]
    patches = [dataclasses.replace(p, mu=0.55 * p.mu) for p in env.contact_patches()]
    limb = dataclasses.replace(default_limb("left_foot", M), sole_local=sole)
    plan = plan_recovery(contacts, M, np.array(com), np.array(vel), patches, limb,
                         TimelineConfig())
    return plan, contacts, patches, limb


def test_record_holds_the_contacts_as_given(table3):
    plan, contacts, _, _ = table3
    rec = json.loads(json.dumps(plan.to_json()))  # JSON-compatible
    assert [c["name"] for c in rec["contacts"]] == ["left_foot", "right_foot"]
    for c, r in zip(contacts, rec["contacts"], strict=True):
        back = ContactSurface.from_json(r)
        assert back.mu == pytest.approx(0.44) and back.model == "corners"
        np.testing.assert_allclose(back.vertices_local, c.vertices_local, atol=1e-6)
        np.testing.assert_allclose(back.origin_world, c.origin_world, atol=1e-6)
    new = ContactSurface.from_json(rec["new_contact"])
    np.testing.assert_allclose(new.origin_world, plan.P, atol=1e-6)
    assert new.mu == pytest.approx(0.55 * 0.8) and rec["surface"] == "slope"
    np.testing.assert_allclose(new.vertices_local, contacts[0].vertices_local, atol=1e-6)
    assert rec["stance"] == ["right_foot"]


def test_recorded_regions_are_those_of_the_recorded_contacts(table3):
    plan, *_ = table3
    rec = plan.to_json()
    contacts = {c["name"]: ContactSurface.from_json(c) for c in rec["contacts"]}
    before = rec["static_regions"]["before"]
    assert before["bounded"]
    want = solve_static_region(list(contacts.values()), M).vertices
    assert_same_polygon(np.array(before["vertices"]), want, 2e-6)
    after = rec["static_regions"]["after"]
    want = solve_static_region([contacts["right_foot"],
                                ContactSurface.from_json(rec["new_contact"])], M).vertices
    assert after["bounded"]
    assert_same_polygon(np.array(after["vertices"]), want, 1e-5)
    assert rec["fall_indicator"]["X_bd"] is not None
    assert plan.timings["static_regions_s"] > 0.0


def test_record_is_compact(table3):
    text = json.dumps(table3[0].to_json())
    assert len(text) < 12000
    assert "0.0000001" not in text  # rounded to 1e-6


@pytest.mark.slow  # end to end: the fast suite stays under a minute
def test_landing_region_from_the_record_is_the_planners(table3):
    plan, contacts, patches, limb = table3
    rec = json.loads(json.dumps(plan.to_json()))
    got = landing_region_from_record(rec, spacing_m=0.1)
    inp = plan.landing_inputs
    want = landing_region([contacts[1]], M, np.array(inp["com_world"]),
                          np.array(inp["com_vel_world"]), patches, limb, spacing_m=0.1)
    assert set(got.points_world) == set(want.points_world)
    for k in want.points_world:
        np.testing.assert_allclose(got.points_world[k], want.points_world[k], atol=1e-5)
        assert (got.feasible[k] == want.feasible[k]).all()
    assert any(v.any() for v in got.feasible.values())


def test_report_draws_the_records_without_replanning(table3, monkeypatch):
    from pushrec_cosim.report import geometry
    from pushrec_cosim.simple_model import static_region, timeline

    plan, *_ = table3
    rec = {"t_s": 0.1, "limb": "left_foot", "infeasible_reason": None, **plan.to_json()}

    def refuse(*args, **kwargs):
        raise AssertionError("the report re-planned")

    monkeypatch.setattr(static_region, "solve_static_region", refuse)
    monkeypatch.setattr(static_region, "static_region", refuse)
    monkeypatch.setattr(timeline, "plan_recovery", refuse)
    row = pd.Series({"plans": json.dumps([rec]), "P": plan.P.tolist()})
    g = geometry.run_geometry(row, pd.DataFrame(), load_environment("env2"), landing=False)
    assert not g.notes
    np.testing.assert_allclose(g.region_before, rec["static_regions"]["before"]["vertices"])
    np.testing.assert_allclose(g.region_after, rec["static_regions"]["after"]["vertices"])
    np.testing.assert_allclose(g.soles_before["left_foot"],
                               ContactSurface.from_json(rec["contacts"][0]).vertices_world[:, :2])
    np.testing.assert_allclose(g.X_bd, rec["fall_indicator"]["X_bd"])
    assert g.sole_after is not None


def test_report_notes_an_unbounded_region(table3):
    from pushrec_cosim.report import geometry

    plan, *_ = table3
    rec = plan.to_json()
    rec["static_regions"]["after"] = {"vertices": None, "bounded": False,
                                      "reason": "unbounded"}
    row = pd.Series({"plans": [rec]})
    g = geometry.run_geometry(row, pd.DataFrame(), None, landing=False)
    assert g.region_after is None and any("unbounded" in n for n in g.notes)
