"""Plant FMU (FMI 2.0 CS): the PyBullet virtual human, torque controlled.

Thin pythonfmu adapter: variables in ``pushrec_cosim.cosim.interface.PLANT``, conventions
in ``pushrec_cosim.cosim.adapter``. ``fmi2DoStep(t, h)`` holds ``tau`` for the
``h / time_step`` physics steps of [t, t + h]; the outputs are the state at t + h.
The module name is unique among the three FMUs (pythonfmu imports it by name).
"""

import sys
from pathlib import Path

_RESOURCES = str(Path(__file__).resolve().parent)
if _RESOURCES not in sys.path:  # the bundled pushrec_cosim first
    sys.path.insert(0, _RESOURCES)

from pushrec_cosim.cosim.adapter import Adapter  # noqa: E402
from pushrec_cosim.cosim.interface import PLANT, SOLES  # noqa: E402


class Plant(Adapter):
    VARS = PLANT
    description = "pushrec-cosim plant: 45-dof virtual human in PyBullet, torque controlled"
    author = "pushrec-cosim"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.plant = None

    def initialize(self, run):
        from pushrec_cosim.plant import PushSpec, PyBulletPlant

        push = run.scenario.push
        self.plant = PyBulletPlant(run.environment(), time_step_s=run.plant.time_step,
                                   solver_iterations=run.plant.solver_iterations,
                                   initial_posture=run.scenario.initial_posture,
                                   initial_com_ahead_m=run.scenario.initial_com_ahead_m)
        self.plant.set_push(PushSpec(push.link, tuple(push.force), push.onset, push.duration))
        self._publish(self.plant.observe())

    def do_step(self, current_time, step_size):
        if self.refuse_step():
            return False
        from pushrec_cosim.errors import PlantDiverged

        p = self.plant
        n_sub = round(step_size / p.time_step_s)
        if n_sub < 1 or abs(n_sub * p.time_step_s - step_size) > 1e-9:
            return self.fail(f"Plant: step {step_size} s is not a whole multiple of the "
                             f"physics step {p.time_step_s} s")
        if abs(current_time - p._time_s) > 1e-9:
            return self.fail(f"Plant: doStep at t={current_time} s but the plant is at "
                             f"t={p._time_s} s (steps must follow each other)")
        try:
            p.step(self.values["tau"], n_sub)
            obs = p.observe()
        except PlantDiverged as exc:
            return self.fail(f"plant diverged: {exc}")
        except Exception as exc:  # noqa: BLE001 - pythonfmu makes exceptions fatal
            return self.fail(f"plant: {type(exc).__name__}: {exc}")
        self._publish(obs)
        return True

    def _publish(self, obs):
        v = self.values
        v["q"][:], v["v"][:] = obs.q, obs.v
        v["com"][:], v["com_vel"][:] = obs.com_world, obs.com_velocity_world
        for s in SOLES:
            v[f"{s}_contact"] = bool(obs.sole_in_contact[s])
            v[f"{s}_wrench"][:] = obs.sole_wrench_world[s]
        v["fallen"], v["fall_reason"] = bool(obs.fallen), obs.fall_reason or ""

    def terminate(self):
        if self.plant is not None:
            self.plant.close()
            self.plant = None
