"""Individual FMU parameters override the run JSON; derived fields follow."""

import pytest
from helpers.paper import study_file

from pushrec_cosim.cosim.params import with_overrides
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study import load_study


@pytest.fixture(scope="module")
def table3():
    return load_study(study_file(3)).base_run()  # an absolute path: any working directory


def test_no_override_is_the_same_run(table3):
    assert with_overrides(table3, {}) is table3
    assert with_overrides(table3, {"method.step_time": 0.2}) is table3


def test_override_resolves_derived_fields(table3):
    run = with_overrides(table3, {"scenario.push.force": [0.0, 300.0, 0.0], "method.h_pst": 2})
    assert run.scenario.push.magnitude == 300.0
    assert run.method.planner_step == pytest.approx(0.28)
    assert run.method.effective_post_step_time == pytest.approx(0.56)
    assert run.scenario.environment_spec == table3.scenario.environment_spec


def test_environment_override_loads_the_shipped_one(table3):
    run = with_overrides(table3, {"scenario.environment": "env1"})
    assert run.scenario.environment == "env1"
    assert len(run.scenario.environment_spec["surface"]) == 1


def test_bad_override_names_the_fmu_parameters(table3):
    with pytest.raises(StudySpecError, match="FMU parameters"):
        with_overrides(table3, {"method.controller_period": 0.0015})


def test_an_override_keeps_the_plant_settings(table3):
    plant = table3.plant.model_copy(update={"self_collision": False, "muscle_max_speed": 30.0,
                                            "muscle_curvature": 0.5})
    run = with_overrides(table3.model_copy(update={"plant": plant}), {"method.h_pst": 2})
    assert (run.plant.self_collision, run.plant.muscle_max_speed,
            run.plant.muscle_curvature) == (False, 30.0, 0.5)
    assert run.method.h_pst == 2
