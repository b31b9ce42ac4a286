"""The offline operations (whole-body state -> simple model) and their margins."""

import numpy as np
import pytest

from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.recovery.offline import (
    current_contacts,
    effective_sole_local,
    plan_at_t_br,
)
from pushrec_cosim.simple_model.timeline import TimelineConfig

SOLES = {"left_foot": (np.array([-0.1, 0.0, 0.0]), np.eye(3)),
         "right_foot": (np.array([0.1, 0.0, 0.0]), np.eye(3))}
BOTH = {"left_foot": True, "right_foot": True}


def test_current_contacts_take_the_controllers_margins():
    env = load_environment("env1")
    full = current_contacts(SOLES, BOTH, env.contact_patches(), 79.0)
    reduced = current_contacts(SOLES, BOTH, env.contact_patches(), 79.0,
                               effective_sole_local(0.02), friction_fraction=0.5)
    assert [c.mu for c in full] == [0.8, 0.8]
    assert [c.mu for c in reduced] == [0.4, 0.4]
    assert np.ptp(reduced[0].vertices_local[:, 0]) == pytest.approx(0.09 - 0.04)


def test_a_planned_step_keeps_the_surfaces_own_friction_for_the_controller():
    """The planner plans with mu 0.4 but commands the target surface's 0.8: the
    controller applies its friction fraction itself (no double margin)."""
    env = load_environment("env1")
    contacts = current_contacts(SOLES, BOTH, env.contact_patches(), 79.0,
                                effective_sole_local(0.02), friction_fraction=0.5)
    off = plan_at_t_br(0.1, np.array([0.0, 0.035, 0.858]), np.array([0.0, -0.53, 0.0]),
                       contacts, env, "left_foot", TimelineConfig(), 79.0,
                       effective_sole_local(0.02), friction_fraction=0.5)
    assert off.infeasible_reason is None and off.command is not None
    assert off.command.mu == pytest.approx(0.8)
    assert off.command.target_position_world[1] < -0.15            # behind (Table IV)


def test_a_hand_that_holds_is_not_a_limb_candidate():
    """A hand is added, never moved: with the right hand on env3's wall, the automatic
    choice does not plan it again (the same push without it offers the hand)."""
    from pushrec_cosim.model import hand
    from pushrec_cosim.simple_model.contact import contact_on_patch, table1_contacts

    env = load_environment("env3")
    wall = env.patch("wall.front")
    palm = contact_on_patch("right_hand", wall, np.array([0.5, 0.06, 0.95]),
                            hand.palm_rectangle_local(), 0.5 * 79.0 * 9.81)
    com, vel = np.array([0.02, 0.06, 0.86]), np.array([0.7, 0.0, 0.0])
    feet = table1_contacts(79.0)
    free = plan_at_t_br(0.1, com, vel, feet, env, "auto", TimelineConfig(), 79.0, hands=True)
    assert "right_hand" in [c["limb"] for c in free.limb_choice["candidates"]]
    held = plan_at_t_br(0.1, com, vel, [*feet, palm], env, "auto", TimelineConfig(), 79.0,
                        hands=True)
    assert "right_hand" not in [c["limb"] for c in held.limb_choice["candidates"]]
