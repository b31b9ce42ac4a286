"""The feasible landing region contains the planner's P and excludes the stance sole."""

import numpy as np
from helpers.paper import state_after_push

from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.contact import table1_contacts
from pushrec_cosim.simple_model.landing_region import landing_region_from_t_br
from pushrec_cosim.simple_model.support_change import SupportChangeConfig, default_limb


def test_table4_region_contains_the_planned_P():
    env_name, com, vel = state_after_push(4)  # Table IV: a backward push
    com, vel = np.array(com), np.array(vel)
    env = load_environment(env_name)
    p = plan(env, com, vel)
    lr = landing_region_from_t_br(table1_contacts(), 79.0, com, vel, env.contact_patches(),
                                  default_limb(), 0.2, SupportChangeConfig())
    ok = lr.feasible_points()["ground"]
    assert len(ok) >= 3 and lr.feasible["ground"].sum() < len(lr.feasible["ground"])
    nearest = np.min(np.linalg.norm(ok[:, :2] - p.P[:2], axis=1))
    assert nearest <= lr.spacing_m * np.sqrt(2) + 1e-9
    # backward push: every feasible P is behind the feet, none on the right stance sole
    assert np.all(ok[:, 1] < 0.0)
    right = table1_contacts()[1].vertices_world
    on_right = (ok[:, 0] >= right[:, 0].min()) & (ok[:, 0] <= right[:, 0].max()) & \
        (ok[:, 1] >= right[:, 1].min()) & (ok[:, 1] <= right[:, 1].max())
    assert not on_right.any()
