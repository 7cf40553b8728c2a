"""The paper's figures (Figs. 2, 4-7 and 9-15) from a reproduction's results."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from cdrr_pin.scenario.config import Scenario
from cdrr_pin.sim.result import SimResult


def make_figures(
    s: Scenario, out: Path, results: dict[str, SimResult], log: Callable[[str], None]
) -> list[Path]:
    """The paper's Figs. 2, 4-7 and 9-15 from this run."""
    from cdrr_pin.planning import cross_body_reach_path, paper_hand_path, plan
    from cdrr_pin.plotting.planning import plot_jla_comparison
    from cdrr_pin.plotting.results import (
        plot_errors,
        plot_forces,
        plot_hand_path,
        plot_joints,
        windows_of,
    )
    from cdrr_pin.scenario.runner import build_robot, initial_configuration

    lyap0 = results["6.1.1_lyapunov"]
    lyap = results["6.1.2_lyapunov"]
    ctl = results["6.2.1_computed_torque_like"]
    comp = results["6.2.1_computed_torque_like_compensated"]
    win = windows_of(lyap)
    written: list[Path] = []

    robot = build_robot(s)
    q0 = initial_configuration(s, robot)
    plan_dt = 1e-3
    paper_path, reach = paper_hand_path(robot, q0), cross_body_reach_path(robot, q0)
    plans = [
        plan(robot, p, q0, s.duration, plan_dt, params=s.trajectory.planner, jla=j)
        for p in (paper_path, reach)
        for j in (True, False)
    ]
    written.append(
        plot_jla_comparison(
            plans[0], plans[1], plans[2], plans[3], out / "fig02_jla_joint_paths.png"
        )
    )
    nominal, perturbed = {"Lyapunov": lyap0}, {"Lyapunov": lyap}
    ctl_pair = {"CTL": ctl, "CTL + compensation": comp}
    comp_lyap = {"CTL + compensation": comp, "Lyapunov": lyap}
    panels = {  # panel → (plot, the title's end); the file is named "{figure}_{panel}.png"
        "joints": (plot_joints, "joint angles"),
        "hand_path": (plot_hand_path, "hand path"),
        "errors": (plot_errors, "hand errors"),
        "forces": (plot_forces, "cable forces"),
    }
    jobs = [  # (figure, panel, results, title)
        (
            "fig04a_lyapunov_nominal",
            "joints",
            nominal,
            "Fig. 4(a) Lyapunov, no uncertainty/disturbance",
        ),
        ("fig04b_lyapunov_nominal", "hand_path", nominal, "Fig. 4(b) Lyapunov, nominal"),
        ("fig05_lyapunov_nominal", "forces", nominal, "Fig. 5 Lyapunov, nominal"),
        (
            "fig06a_lyapunov_perturbed",
            "joints",
            perturbed,
            "Fig. 6(a) Lyapunov with uncertainty and disturbance",
        ),
        ("fig06b_lyapunov_perturbed", "hand_path", perturbed, "Fig. 6(b) Lyapunov, perturbed"),
        ("fig07_lyapunov_perturbed", "forces", perturbed, "Fig. 7 Lyapunov, perturbed"),
        ("fig09_ctl", "joints", ctl_pair, "Fig. 9 computed-torque-like with/without compensation"),
        ("fig10_ctl", "errors", ctl_pair, "Fig. 10 computed-torque-like with/without compensation"),
        ("fig11_ctl", "forces", ctl_pair, "Fig. 11 computed-torque-like with/without compensation"),
        ("fig12_comp_vs_lyapunov", "joints", comp_lyap, "Fig. 12 CTL + compensation vs Lyapunov"),
        (
            "fig13_comp_vs_lyapunov",
            "hand_path",
            comp_lyap,
            "Fig. 13 CTL + compensation vs Lyapunov",
        ),
        ("fig14_comp_vs_lyapunov", "errors", comp_lyap, "Fig. 14 CTL + compensation vs Lyapunov"),
        ("fig15_comp_vs_lyapunov", "forces", comp_lyap, "Fig. 15 CTL + compensation vs Lyapunov"),
    ]
    fn: Any
    for figure, panel, data, head in jobs:
        fn, what = panels[panel]
        name, title = f"{figure}_{panel}.png", f"{head}: {what}"
        if panel == "hand_path":  # 3-D: no time axis to shade
            written.append(fn(data, out / name, title))
        else:  # the nominal runs have no uncertainty or disturbance window
            written.append(fn(data, out / name, title, () if data is nominal else win))
    log(f"wrote {len(written)} figures")
    return written
