"""Hostile pass over ``cdrr-pin optimise``: the comparison table says what it measured.

The optimal motion's JointTrajectory has its own hand as X_des (so that the loop's hand error
is its tracking error), and the table measured its "deviation from the scenario's path" against
that: 0 exactly, whatever the motion did. The deviation must be measured against the path.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("casadi")
pytest.importorskip("adam.casadi")

from cdrr_pin.optimal.study import SAMPLE_DT, compare
from cdrr_pin.paper.scenario import load_paper_scenario
from cdrr_pin.scenario.runner import build_robot


def test_the_optimal_motions_path_deviation_is_measured_against_the_path() -> None:
    s = load_paper_scenario()
    robot = build_robot(s)
    cmp = compare(s, robot, intervals=20)
    row = cmp.table()["optimal"]
    # independent: the optimised joints' hand by forward kinematics, against the scenario's
    # path X_des(t) as the JLA plan samples it, every SAMPLE_DT, trapezoidal rule
    step = round(SAMPLE_DT / (cmp.optimal.t[1] - cmp.optimal.t[0]))
    t = cmp.optimal.t[::step]
    hand = np.array([robot.hand_position(q) for q in cmp.optimal.q[::step]])
    path = cmp.jla.hand_des[::step]
    dev = np.linalg.norm(hand - path, axis=1)
    assert dev.max() > 1e-4  # [m] the motion leaves the path: a zero would be a self-comparison
    assert row["max_path_error"] == pytest.approx(dev.max(), rel=1e-6)
    assert row["path_integral"] == pytest.approx(np.trapezoid(dev**2, t), rel=1e-6)
    # and it is the optimiser's own path term, a trapezoid on its 21 knots (h = 0.5 s; measured
    # 1.49e-4 against 1.67e-4 m^2 s), to that rule's accuracy
    assert row["path_integral"] == pytest.approx(cmp.motion.costs["path"], rel=0.2)
    # the text table: the optimal row shows that deviation; the own-tension row, which has no
    # path columns, shows none (not "nan")
    lines = {line[:24].strip(): line for line in cmp.text().splitlines()}
    assert f"{dev.max():8.4f}" in lines["optimal"]
    assert "nan" not in lines["optimal (own tensions)"]


@pytest.mark.parametrize("g", [["0", "0", "1e9"], ["0", "-9810", "0"], ["nan", "0", "0"]])
def test_an_unphysical_gravity_is_refused_before_any_work(tmp_path, capsys, g) -> None:  # type: ignore[no-untyped-def]
    """Before, 1e9 m/s² reached the symbolic model's check, which blamed the robot: 'adam's
    model ... differs ... by 3.58e-07: the robot was changed after loading'."""
    from cdrr_pin.cli import main
    from cdrr_pin.paper.scenario import paper_scenario_path

    out = tmp_path / "out"
    code = main(["optimise", str(paper_scenario_path()), "--gravity", *g, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "--gravity must be 3 finite numbers [m/s²] of magnitude <= 100" in err
    assert not out.exists()


def test_ctrl_c_during_ipopt_is_an_interrupt_not_a_failed_request() -> None:
    """CasADi turns the KeyboardInterrupt of a Ctrl-C into IPOPT's NonIpopt_Exception_Thrown and
    returns: before, cdrr-pin optimise then printed 'NO optimal motion: the request failed' with
    rc 2, as if the problem were infeasible. SIGINT is sent to this process 1 s into a solve
    that takes far longer (2000 intervals, a margin constraint, a cold start)."""
    import os
    import signal
    import threading
    import time

    from cdrr_pin import load_robot
    from cdrr_pin.paper import PHI0
    from cdrr_pin.planning.optimise_model import symbolic_arm
    from cdrr_pin.planning.optimise_problem import build_problem
    from cdrr_pin.planning.optimise_solve import initial_guess, make_spec, solve

    robot = load_robot()
    q0 = np.array(PHI0)
    request = {"duration": 10.0, "hand_end": robot.hand_position(q0 + 0.2), "q0": q0}
    spec = make_spec(robot, {**request, "intervals": 2000, "min_margin": 4.5})
    problem = build_problem(symbolic_arm(robot), spec)
    guess = initial_guess(robot, spec, None)
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    # as in a terminal: pytest started in the background of a non-interactive shell inherits
    # SIGINT ignored, which the solve leaves ignored on purpose
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            solve(robot, problem, guess)
        assert time.perf_counter() - start < 60.0  # [s] IPOPT stopped at the interrupt
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handler restored
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
