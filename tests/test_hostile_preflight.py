"""Fail fast for the whole scenario: every case's time step and its allocation at t = 0 are
checked before the first case starts, and all the problems are reported at once.

Before, ``cdrr-pin run`` ran two 233 s cases, then refused the third for its time step.
"""

from __future__ import annotations

import pytest
from hostile_inputs import SWEEPS, short_data, write_scenario

from cdrr_pin.cli import main
from cdrr_pin.errors import ScenarioCheckFailed
from cdrr_pin.scenario.config import parse_scenario
from cdrr_pin.scenario.runner import check_cases, run_cases


def three_cases() -> dict:
    data = short_data()
    data["controllers"]["stiff"] = {"kind": "pd_gravity", "kp": 90.0, "kd": 9000.0}
    data["cases"] = [
        {"name": "fine", "controller": "lyapunov"},
        {"name": "too_stiff", "controller": "stiff"},
        {"name": "no_solver", "controller": "lyapunov", "allocator": "qpsolvers:nosuch"},
    ]
    return data


def test_all_problems_are_reported_before_any_case_runs(tmp_path, capsys):
    path = write_scenario(tmp_path, three_cases())
    out = tmp_path / "out"
    code = main(["run", str(path), "--out", str(out), "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2
    assert "2 problem(s) found before running any case" in err
    assert "case 'too_stiff'" in err and "use dt <" in err  # the time step, with the fix
    assert "case 'no_solver'" in err and "nosuch" in err
    assert "case 'fine'" not in err
    assert not list(out.glob("*.npz"))  # nothing ran, not even the fine case


def test_the_checks_raise_one_error_with_every_problem():
    s = parse_scenario(three_cases(), source="three.toml", base=SWEEPS)
    with pytest.raises(ScenarioCheckFailed) as info:
        run_cases(s, ["fine", "too_stiff", "no_solver"], workers=1)
    assert len(info.value.problems) == 2
    assert info.value.problems[0].startswith("case 'too_stiff'")
    assert info.value.problems[1].startswith("case 'no_solver'")
    assert "three.toml" in str(info.value)


def test_a_strict_allocator_infeasible_at_t0_is_a_problem_for_every_case():
    data = short_data()
    data["simulation"]["allocator_options"] = {"strict": True}
    s = parse_scenario(data, source="strict.toml", base=SWEEPS)
    checks = [(c.name, s, c.name, None) for c in s.cases]
    with pytest.raises(ScenarioCheckFailed) as info:
        check_cases(checks)
    assert len(info.value.problems) == len(s.cases)
    for problem in info.value.problems:
        assert "the allocation at t = 0: InfeasibleTorque" in problem and "N·m" in problem


def test_an_infeasible_start_that_the_loop_handles_is_a_note_not_a_refusal():
    # The paper's runs start with the reference moving and the arm at rest: the first
    # allocations are infeasible and the loop applies the least-wrench-error tensions.
    s = parse_scenario(short_data(), source="short.toml", base=SWEEPS)
    notes = check_cases([(c.name, s, c.name, None) for c in s.cases])
    assert len(notes) == len(s.cases) and "the allocation at t = 0 is infeasible" in notes[0]


def test_an_infeasible_start_goes_to_the_log_when_one_is_given():
    """The commands pass their log: the note is one line there, not a Python warning."""
    import warnings

    s = parse_scenario(short_data(), source="short.toml", base=SWEEPS)
    first = s.cases[0].name
    lines: list[str] = []
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        run_cases(s, [first], duration=0.002, workers=1, log=lines.append)
    assert len(lines) == 1 and lines[0].startswith("note: 1 case(s) start with an infeasible")
    assert f"case {first!r}: the allocation at t = 0 is infeasible" in lines[0]
    with pytest.warns(RuntimeWarning, match="start with an infeasible allocation"):
        run_cases(s, [first], duration=0.002, workers=1)
