"""Plant FMU (FMI 2.0 CS): the PyBullet virtual human, torque controlled.

Thin pythonfmu adapter: variables in ``pushrec_cosim.cosim.interface.PLANT``, conventions
in ``pushrec_cosim.cosim.adapter``; the ``plant_engine`` parameter may put the fake plant
of the tests in PyBullet's place (``pushrec_cosim.plant.factory``). ``fmi2DoStep(t, h)``
holds ``tau`` for the ``h / time_step`` physics steps of [t, t + h]; the outputs are the
state at t + h. The module name is unique among the three FMUs (pythonfmu imports it by name).
"""

import pushrec_fmu_bootstrap  # noqa: F401, I001 - first: the bundled pushrec_cosim

from pythonfmu.enums import Fmi2Status

from pushrec_cosim.cosim.adapter import Adapter, store
from pushrec_cosim.cosim.codec import encode_observation
from pushrec_cosim.cosim.interface import PLANT


class Plant(Adapter):
    VARS = PLANT
    description = "pushrec-cosim plant: 45-dof virtual human in PyBullet, torque controlled"
    author = "pushrec-cosim"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.plant = None
        self.time_s = 0.0  # of the last published state

    def initialize(self, run):
        from pushrec_cosim.plant.factory import plant_for_run

        self.plant = plant_for_run(run, engine=self.settings["plant_engine"])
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
        if abs(current_time - self.time_s) > 1e-9:
            return self.fail(f"Plant: doStep at t={current_time} s but the plant is at "
                             f"t={self.time_s} s (steps must follow each other)")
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
        self.time_s = obs.time_s
        was_fallen = self.values["fallen"]
        store(self.values, encode_observation(obs))
        if obs.fallen and not was_fallen:  # the Integer output's words, once
            self.log(f"Plant: fallen at t={obs.time_s:.3f} s (fall_code "
                     f"{self.values['fall_code']}): {obs.fall_reason}", Fmi2Status.warning)

    def terminate(self):
        if self.plant is not None:
            self.plant.close()
            self.plant = None
