"""The Integer codes of the reasons (Plant fall_code, Planner infeasible_code)."""


def test_reasons_have_integer_codes():
    from pushrec_cosim.cosim.interface import OTHER_CODE, fall_code, infeasible_code

    assert fall_code(None) == 0 and fall_code("pelvis below 0.5 m") == 1
    assert fall_code("left_hand touches the environment") == 2
    assert fall_code("self_collision: a/b 3.0 mm") == 3
    assert fall_code("fall at t=0.30 s: scripted fall") == OTHER_CODE
    assert infeasible_code(None) == 0
    assert infeasible_code("planner infeasible (no_contacts): no contacts ...") == 1
    assert infeasible_code("planner infeasible (something_new): ...") == OTHER_CODE
    assert infeasible_code("planner infeasible") == infeasible_code(
        "planner infeasible (infeasible): x")
