"""Controller FMU (FMI 2.0 CS): the whole-body kinetic-energy QP controller.

Thin pythonfmu adapter: variables in ``pushrec_cosim.cosim.interface.CONTROLLER``,
conventions in ``pushrec_cosim.cosim.adapter``. ``fmi2DoStep(t, h)`` computes the torques
for the state at t (inputs set before the call); they are the outputs right after it and
are meant to be held over [t, t + h]. A new ``command_id`` hands the command to the
controller. A communication step h may be a whole fraction of the controller period (for
a Jacobi master such as libcosim, so that the loop is delayed by h, not by one period):
the torques are then computed at the multiples of the period and when a new command
arrives, and held in between (h = period, the FMPy master: computed at every step).
Before the first state arrives (q all zero, a Jacobi master's first step) the torques stay
zero (logged, Warning). A failed QP is logged (status Error) as ``controller QP failed: ...`` and the call returns
fmi2Error (see ``pushrec_cosim.cosim.adapter``).
"""

import pushrec_fmu_bootstrap  # noqa: F401, I001 - first: the bundled pushrec_cosim

from pythonfmu.enums import Fmi2Status

from pushrec_cosim.cosim.adapter import Adapter, store
from pushrec_cosim.cosim.codec import decode_command, encode_controller_output
from pushrec_cosim.cosim.interface import CONTROLLER


class Controller(Adapter):
    VARS = CONTROLLER
    description = "pushrec-cosim whole-body controller: kinetic-energy QP (paper Sec. III)"
    author = "pushrec-cosim"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.unit = None
        self._command_id = 0  # the last command_id handed to the unit
        self._stepped = False  # a state has been computed on

    def initialize(self, run):
        from pushrec_cosim.model.vh import build_vh
        from pushrec_cosim.recovery.roles import ControllerUnit

        self.unit = ControllerUnit(run, build_vh())
        self.period_s = run.method.controller_period

    def do_step(self, current_time, step_size):
        if self.refuse_step():
            return False
        period, v = self.period_s, self.values
        n = period / step_size
        if step_size > period * (1 + 1e-9) or abs(n - round(n)) > 1e-6:
            return self.fail(f"Controller: communication step {step_size} s does not divide "
                             f"the controller period {period} s")
        on_period = abs(current_time - round(current_time / period) * period) <= 1e-9
        if not on_period and v["command_id"] == self._command_id:
            return True  # between two periods and no new command: the outputs are held
        if not self._stepped and not v["q"].any():
            # a Jacobi master's first step (FMPy's SSP simulator starts every connection at
            # 0): no state yet, not a wrong one; zero torques until the Plant's state arrives
            self.log(f"Controller: no state at t={current_time} s (q all zero: the Plant's "
                     "outputs have not arrived); tau held at zero", Fmi2Status.warning)
            return True
        from pushrec_cosim.errors import ControllerQPFailed

        try:
            return self._step(current_time, v)
        except ControllerQPFailed as exc:
            return self.fail(f"controller QP failed: {exc}")
        except Exception as exc:  # noqa: BLE001 - pythonfmu makes exceptions fatal
            return self.fail(f"controller: {type(exc).__name__}: {exc}")

    def _step(self, current_time, v):
        # the unit takes a command only when its id changes: decode it only then
        command = decode_command(v) if v["command_id"] != self._command_id else None
        out = self.unit.step(current_time, v["q"].copy(), v["v"].copy(),
                             self.flag("contact"), command, v["command_id"])
        self._command_id = v["command_id"]
        self._stepped = True
        store(v, encode_controller_output(out))
        return True
