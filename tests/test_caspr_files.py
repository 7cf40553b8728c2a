"""The CASPR importer on synthetic files: every joint type, every refusal, the CLI.

Each joint type is checked on a small model written here (the type under test, then an R_Y
link with offsets everywhere, "joint"-referenced inertia and attachments on one link and
"com"-referenced on the other) against the independent reading of tests/caspr_reference.py.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from caspr_reference import Reference

from cdrr_pin import load_robot
from cdrr_pin.caspr import JOINT_CHAINS, CasprImportWarning, import_caspr
from cdrr_pin.cli import main
from cdrr_pin.errors import CasprFileError, CasprUnsupported, InvalidArgument

DATA = Path(__file__).parent / "data" / "caspr"

BODIES = """<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE bodies_system SYSTEM "../../../templates/bodies.dtd">
<bodies_system>
  <links display_range="-1 1 -1 1 -1 1" view_angle="0 0">
    <link_rigid num="1" name="First Link">
      <joint type="{type}" {axis} q_initial="{q0}" q_min="{lo}" q_max="{hi}"/>
      <physical>
        <mass>1.7</mass>
        <com_location>0.03 -0.02 0.11</com_location>
        <end_location>0.05 0.0 0.25</end_location>
        <inertia ref="joint">
          <Ixx>0.03125</Ixx><Iyy>0.0341</Iyy><Izz>0.00821</Izz>
          <Ixy>0.00052</Ixy><Ixz>-0.00531</Ixz><Iyz>0.00394</Iyz>
        </inertia>
      </physical>
      <parent><num>0</num><location>0.1 0.05 -0.2</location></parent>
    </link_rigid>
    <link_rigid num="2" name="second">
      <joint type="R_Y" q_initial="0.2" q_min="-2" q_max="2"/>
      <physical>
        <mass>0.9</mass>
        <com_location>0.01 0.02 0.13</com_location>
        <end_location>0.0 0.03 0.3</end_location>
        <inertia ref="com">
          <Ixx>0.008</Ixx><Iyy>0.009</Iyy><Izz>0.002</Izz>
          <Ixy>0.0003</Ixy><Ixz>0.0</Ixz><Iyz>-0.0002</Iyz>
        </inertia>
      </physical>
      <parent><num>1</num><location>0.02 -0.01 0.25</location></parent>
    </link_rigid>
  </links>
</bodies_system>
"""

CABLE = """    <cable_ideal name="{name}" attachment_reference="{ref}">
      <properties><force_min>{fmin}</force_min><force_max>60</force_max></properties>
      <attachments>
{points}
      </attachments>
    </cable_ideal>
"""

POINT = "        <attachment><link>{link}</link><location>{loc}</location></attachment>"


def _cables(cables: list[tuple[str, str, list[tuple[int, str]]]], default: str = "s") -> str:
    body = "".join(
        CABLE.format(
            name=name,
            ref=ref,
            fmin=2.0,
            points="\n".join(POINT.format(link=k, loc=loc) for k, loc in pts),
        )
        for name, ref, pts in cables
    )
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        '<!DOCTYPE cables SYSTEM "../../../templates/cables.dtd">\n'
        f'<cables default_cable_set="{default}">\n  <cable_set id="s">\n{body}  </cable_set>\n'
        "</cables>\n"
    )


#: straight cables on both links (joint and com references) and one routed base → 1 → 2
SYNTHETIC_CABLES = [
    ("a", "joint", [(0, "0.5 0.3 0.6"), (1, "0.04 0.02 0.2")]),
    ("b", "com", [(0, "-0.4 0.2 0.7"), (2, "0.02 -0.03 0.1")]),
    ("c", "joint", [(0, "0.3 -0.5 -0.4"), (1, "-0.03 0.0 0.18"), (2, "0.0 0.02 0.25")]),
    ("d", "com", [(2, "-0.02 0.0 0.05"), (0, "-0.3 -0.4 0.9")]),  # base point last
]


def _write(tmp_path: Path, joint_type: str, cables=SYNTHETIC_CABLES) -> tuple[Path, Path]:
    n = len(JOINT_CHAINS[joint_type])
    axis = 'axis="0.3 -0.5 0.8"' if joint_type.endswith("AXIS") else ""
    bodies = tmp_path / "synthetic_bodies.xml"
    bodies.write_text(
        BODIES.format(
            type=joint_type,
            axis=axis,
            q0=" ".join(["0.1"] * n),
            lo=" ".join(["-3"] * n),
            hi=" ".join(["3"] * n),
        )
    )
    cables_path = tmp_path / "synthetic_cables.xml"
    cables_path.write_text(_cables(cables))
    return bodies, cables_path


def _quiet_import(*args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CasprImportWarning)
        return import_caspr(*args, **kw)


@pytest.mark.parametrize("joint_type", sorted(JOINT_CHAINS))
def test_every_joint_type(tmp_path, joint_type):
    """Hand, M, G, cable lengths and A = −Lᵀ equal the hand derivation at random q."""
    bodies, cables = _write(tmp_path, joint_type)
    result = _quiet_import(bodies, cables, tmp_path / "out")
    ref = Reference(bodies, cables)
    model = pin.buildModelFromUrdf(str(result.urdf))
    data = model.createData()
    expected_order = [2, 1, 0, 3] if joint_type == "S_FIXED_XYZ" else list(range(ref.nq))
    assert list(result.caspr_index) == expected_order  # S_FIXED_XYZ: URDF joints z, y, x
    idx = expected_order
    rng = np.random.default_rng(7)
    for _ in range(4):
        qc = rng.uniform(-1.4, 1.4, ref.nq)
        q = result.from_caspr(qc)
        np.testing.assert_array_equal(result.to_caspr(q), qc)
        pin.framesForwardKinematics(model, data, q)
        hand = data.oMf[model.getFrameId("hand")].translation
        np.testing.assert_allclose(hand, ref.end_point(qc), atol=1e-12)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        np.testing.assert_allclose(m, ref.mass_matrix(qc)[np.ix_(idx, idx)], atol=1e-8)
        g = pin.computeGeneralizedGravity(model, data, q)
        np.testing.assert_allclose(g, ref.gravity(qc)[idx], atol=1e-8)
    straight = [c for c in SYNTHETIC_CABLES if len(c[2]) == 2]
    cables2 = tmp_path / "straight_cables.xml"
    cables2.write_text(_cables(straight))
    result2 = _quiet_import(bodies, cables2, tmp_path / "out2")
    robot = load_robot(result2.urdf, result2.cables)
    ref2 = Reference(bodies, cables2)
    for _ in range(3):
        qc = rng.uniform(-1.4, 1.4, ref.nq)
        q = result2.from_caspr(qc)
        np.testing.assert_allclose(robot.cable_lengths(q), ref2.cable_lengths(qc), atol=1e-12)
        np.testing.assert_allclose(
            robot.structure_matrix(q), -ref2.length_jacobian(qc).T[idx], atol=1e-7
        )


def test_joint_limits_and_initial_configuration(tmp_path):
    """CASPR's q_min/q_max become the URDF limits; q_initial is reported in the URDF's order."""
    bodies, cables = _write(tmp_path, "S_FIXED_XYZ")
    result = _quiet_import(bodies, cables, tmp_path / "out")
    model = pin.buildModelFromUrdf(str(result.urdf))
    np.testing.assert_array_equal(model.lowerPositionLimit, [-3, -3, -3, -2])
    np.testing.assert_array_equal(model.upperPositionLimit, [3, 3, 3, 2])
    np.testing.assert_array_equal(result.q_initial, [0.1, 0.1, 0.1, 0.2])


# --- refusals: each names the file and the element --------------------------------------------


def _bad_bodies(tmp_path: Path, old: str, new: str, joint_type: str = "R_X") -> tuple[Path, Path]:
    bodies, cables = _write(tmp_path, joint_type)
    text = bodies.read_text()
    assert old in text
    bodies.write_text(text.replace(old, new, 1))
    return bodies, cables


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (
            '<!DOCTYPE bodies_system SYSTEM "../../../templates/bodies.dtd">',
            '<!DOCTYPE cables SYSTEM "../../../templates/cables.dtd">',
            r"synthetic_bodies\.xml: DOCTYPE 'cables' is not a CASPR bodies file's",
        ),
        (
            "templates/bodies.dtd",
            "templates/trajectories.dtd",
            r"synthetic_bodies\.xml: DOCTYPE names the DTD .*trajectories\.dtd.*not CASPR's "
            r"bodies\.dtd",
        ),
        (
            "<mass>1.7</mass>",
            "",
            r"synthetic_bodies\.xml: <physical> \(line 7\): missing <mass> element",
        ),
        (
            'type="R_X"',
            'type="R_W"',
            r'synthetic_bodies\.xml: <joint type="R_W"> \(line 6\): unknown joint type \'R_W\'',
        ),
        (
            "<num>1</num>",
            "<num>3</num>",
            r"synthetic_bodies\.xml: <num> \(line \d+\): parent link 3 out of range",
        ),
        (
            'num="2"',
            'num="5"',
            r'synthetic_bodies\.xml: <link_rigid num="5" name="second"> \(line \d+\): '
            r"link number 5 does not match its order 2",
        ),
        ("<mass>1.7</mass>", "<mass>nan</mass>", r"<mass> \(line 8\): <mass> must be finite"),
        ('q_min="-3"', 'q_min="4"', r"q_min\[0\] = 4 is above q_max\[0\] = 3"),
        (
            "<Izz>0.00821</Izz>",
            "<Izz>-0.5</Izz>",
            r"<inertia> \(line 11\): the rotational inertia .* a negative one",
        ),
        ('ref="joint"', 'ref="centre"', r"attribute ref must be 'com' or 'joint'"),
        ("<bodies_system>", "<bodies_system><oops>", r"not well-formed XML"),
    ],
)
def test_bad_bodies_file(tmp_path, old, new, match):
    bodies, cables = _bad_bodies(tmp_path, old, new)
    with pytest.raises(CasprFileError, match=match):
        import_caspr(bodies, cables, tmp_path / "out")
    assert not (tmp_path / "out").exists()  # nothing written for a refused model


def test_spatial_joint_refused_by_name(tmp_path):
    bodies, cables = _bad_bodies(tmp_path, 'type="R_X"', 'type="SPATIAL_EULER_XYZ"')
    with pytest.raises(CasprUnsupported, match=r"SPATIAL_EULER_XYZ is a spatial .* not model") as e:
        import_caspr(bodies, cables, tmp_path / "out")
    assert e.value.feature == "SPATIAL_EULER_XYZ"


def test_actuated_joint_refused_by_name(tmp_path):
    bodies, cables = _bad_bodies(tmp_path, 'type="R_X"', 'type="R_X" actuated="true"')
    with pytest.raises(
        CasprUnsupported,
        match=r'<joint type="R_X"> \(line 6\): the R_X joint is '
        r"actuated",
    ):
        import_caspr(bodies, cables, tmp_path / "out")


def test_entity_declarations_refused(tmp_path):
    bodies, cables = _write(tmp_path, "R_X")
    text = bodies.read_text().replace(
        '"../../../templates/bodies.dtd">',
        '"bodies.dtd" [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;">]>',
    )
    bodies.write_text(text)
    with pytest.raises(CasprFileError, match=r"<!ENTITY a> \(line 2\): entity declarations"):
        import_caspr(bodies, cables, tmp_path / "out")


def test_missing_file_and_wrong_kind(tmp_path):
    bodies, cables = _write(tmp_path, "R_X")
    with pytest.raises(CasprFileError, match=r"nope\.xml: CASPR bodies file not found"):
        import_caspr(tmp_path / "nope.xml", cables, tmp_path / "out")
    with pytest.raises(
        CasprFileError,
        match=r"synthetic_bodies\.xml: DOCTYPE 'bodies_system' is "
        r"not a CASPR cables file's",
    ):
        import_caspr(bodies, bodies, tmp_path / "out")


@pytest.mark.parametrize(
    ("cables", "cable_set", "exc", "match"),
    [
        (
            SYNTHETIC_CABLES,
            "nope",
            CasprFileError,
            r"synthetic_cables\.xml: <cables> \(line 3\): cable set 'nope' does not exist; sets in "
            r"the file: 's'",
        ),
        (
            [("a", "joint", [(0, "1 0 0"), (3, "0 0 0")])],
            None,
            CasprFileError,
            r"<link> \(line \d+\): link 3 out of range: the bodies file .* has links 1\.\.2",
        ),
        (
            [("a", "joint", [(1, "1 0 0"), (2, "0 0 0")])],
            None,
            CasprUnsupported,
            r"cable 'a' runs between links 1, 2 with neither end on the base",
        ),
        (
            [("a", "joint", [(0, "1 0 0")])],
            None,
            CasprFileError,
            r"cable 'a' has 1 attachment\(s\); a cable needs 2 or more",
        ),
        (
            [("a", "middle", [(0, "1 0 0"), (1, "0 0 0")])],
            None,
            CasprFileError,
            r"attachment_reference must be 'com' or 'joint', got 'middle'",
        ),
        (
            [("a", "joint", [(0, "1 0"), (1, "0 0 0")])],
            None,
            CasprFileError,
            r"<location> \(line \d+\): <location> must hold 3 number\(s\), got 2",
        ),
    ],
)
def test_bad_cables_file(tmp_path, cables, cable_set, exc, match):
    bodies, _ = _write(tmp_path, "R_X")
    path = tmp_path / "synthetic_cables.xml"
    path.write_text(_cables(cables))
    with pytest.raises(exc, match=match):
        import_caspr(bodies, path, tmp_path / "out", cable_set=cable_set)


@pytest.mark.parametrize(
    ("tag", "match"),
    [
        ("cable_passive_linear_spring", r"is a passive spring \(not actuated\)"),
        ("cable_vsd_polynomial", r"is a variable-stiffness cable model"),
    ],
)
def test_cable_models_refused_by_name(tmp_path, tag, match):
    bodies, cables = _write(tmp_path, "R_X")
    cables.write_text(cables.read_text().replace("cable_ideal", tag))
    with pytest.raises(CasprUnsupported, match=match) as e:
        import_caspr(bodies, cables, tmp_path / "out")
    assert e.value.feature == tag


def test_linear_spring_cables_become_elastic_cables(tmp_path):
    """CASPR's <cable_linear_spring> (k = K / length) is written as EA = K and loads elastic."""
    bodies, cables = _write(tmp_path, "R_X", [c for c in SYNTHETIC_CABLES if len(c[2]) == 2])
    text = cables.read_text().replace("cable_ideal", "cable_linear_spring")
    text = text.replace("<force_max>60</force_max>", "<force_max>60</force_max><K>8.0e4</K>")
    cables.write_text(text)
    result = _quiet_import(bodies, cables, tmp_path / "out")
    assert "EA = 80000.0" in result.cables.read_text()
    robot = load_robot(result.urdf, result.cables)
    assert [c.ea for c in robot.cables] == [80000.0] * 3
    cables.write_text(text.replace("<K>8.0e4</K>", "", 1))
    with pytest.raises(CasprFileError, match=r"<properties> \(line \d+\): missing <K> element"):
        import_caspr(bodies, cables, tmp_path / "out2")
    cables.write_text(text.replace("<K>8.0e4</K>", "<K>-1</K>", 1))
    with pytest.raises(CasprFileError, match=r"<K> \(line \d+\): cable 'a': K = -1 N"):
        import_caspr(bodies, cables, tmp_path / "out3")


def test_pulley_attachment_refused_by_name(tmp_path):
    bodies, cables = _write(tmp_path, "R_X")
    text = (
        cables.read_text()
        .replace("<attachment><link>0</link>", "<base_rotating_pulley><link>0</link>", 1)
        .replace("</location></attachment>", "</location></base_rotating_pulley>", 1)
    )
    cables.write_text(text)
    with pytest.raises(
        CasprUnsupported,
        match=r"<base_rotating_pulley> \(line \d+\): cable 'a': "
        r"<base_rotating_pulley> is a rotating pulley",
    ):
        import_caspr(bodies, cables, tmp_path / "out")


@pytest.mark.parametrize(
    ("model", "cable_set", "match"),
    [
        ("BMArm", "vsd_test", r"BMArm_cables\.xml: <cable_vsd_polynomial name=\"cable 1\">"),
        ("RoboyLeftArm", None, r"RoboyLeftArm_cables\.xml: .* runs between links"),
        # CASPR gives BioBiped's cables force_max = 1e8 N (unbounded), beyond what the cable
        # files accept; its cables also run between links
        (
            "BioBiped_one_leg",
            None,
            r"BioBiped_one_leg_cables\.xml: <properties> \(line 7\): cable "
            r"'1': force_min = 0 N, force_max = 1e\+08 N: beyond the 1e\+06 N",
        ),
        ("4U_modular_units_arm", None, r"4U_modular_units_arm_cables\.xml: .* runs between links"),
    ],
)
def test_caspr_models_refused_by_name(tmp_path, model, cable_set, match):
    with pytest.raises(CasprFileError, match=match):
        import_caspr(
            DATA / f"{model}_bodies.xml", DATA / f"{model}_cables.xml", tmp_path, cable_set
        )


# --- zero inertia: a warning, and --min-inertia ---------------------------------------------


def test_zero_inertia_warns_and_min_inertia_raises_it(tmp_path):
    """CAREX's Izz = 0: M is singular with the elbow straight; --min-inertia fixes it, loudly."""
    carex = (DATA / "CAREX_bodies.xml", DATA / "CAREX_cables.xml")
    with pytest.warns(
        CasprImportWarning, match=r"zero principal inertia .* 'Upper Arm'.*'Forearm'"
    ):
        plain = import_caspr(*carex, tmp_path / "plain")
    model = pin.buildModelFromUrdf(str(plain.urdf))
    m = pin.crba(model, model.createData(), np.zeros(4))
    m = np.triu(m) + np.triu(m, 1).T
    assert abs(np.linalg.eigvalsh(m)[0]) < 1e-15  # straight arm: q3 turns nothing
    with pytest.warns(
        CasprImportWarning,
        match=r"'Upper Arm': principal inertias raised from "
        r"\[0\.0, 0\.0225, 0\.0225\] to \[1e-06, 0\.0225, 0\.0225\]",
    ):
        fixed = import_caspr(*carex, tmp_path / "fixed", min_inertia=1e-6)
    model = pin.buildModelFromUrdf(str(fixed.urdf))
    m = pin.crba(model, model.createData(), np.zeros(4))
    m = np.triu(m) + np.triu(m, 1).T
    # about the arm's axis: the two links' raised Izz, 1e-6 each
    assert np.linalg.eigvalsh(m)[0] == pytest.approx(2e-6, rel=1e-9)
    assert 'izz="1e-06"' in fixed.urdf.read_text()
    assert "--min-inertia" in fixed.report.read_text()
    with pytest.raises(InvalidArgument, match=r"min_inertia must be a finite number in \(0, 1\]"):
        import_caspr(*carex, tmp_path / "bad", min_inertia=float("nan"))


# --- the command line ------------------------------------------------------------------------


def test_cli_import_caspr(tmp_path, capsys):
    rc = main(
        [
            "import-caspr",
            str(DATA / "C-Leg_bodies.xml"),
            str(DATA / "C-Leg_cables.xml"),
            "--out",
            str(tmp_path),
        ]
    )
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert "model 'C-Leg': 3 coordinates, cable set 'basic_4_cables'" in out
    assert "zero principal inertia" in err  # C-Leg's thigh has Iyy = 0
    robot = load_robot(tmp_path / "C-Leg.urdf", tmp_path / "C-Leg.cables.toml")
    assert (robot.nq, robot.ncables) == (3, 4)
    rc = main(
        [
            "import-caspr",
            str(DATA / "C-Leg_bodies.xml"),
            str(DATA / "C-Leg_cables.xml"),
            "--out",
            str(tmp_path),
            "--cable-set",
            "nope",
        ]
    )
    out, err = capsys.readouterr()
    assert rc == 2
    assert "C-Leg_cables.xml: <cables> (line 3): cable set 'nope' does not exist" in err


def test_min_inertia_changes_carex_mass_matrix_by_at_most_its_sum(tmp_path):
    """Raising both links' Izz from 0 to 1e-6 kg m² moves M by at most 2e-6 anywhere."""
    carex = (DATA / "CAREX_bodies.xml", DATA / "CAREX_cables.xml")
    plain = _quiet_import(*carex, tmp_path / "plain")
    fixed = _quiet_import(*carex, tmp_path / "fixed", min_inertia=1e-6)
    a = pin.buildModelFromUrdf(str(plain.urdf))
    b = pin.buildModelFromUrdf(str(fixed.urdf))
    rng = np.random.default_rng(11)
    for _ in range(20):
        q = rng.uniform(-3, 3, 4)
        dm = pin.crba(b, b.createData(), q) - pin.crba(a, a.createData(), q)
        assert 0 < np.abs(dm).max() <= 2e-6 + 1e-15


def test_triangle_inequality_broken_warns(tmp_path):
    """An inertia no rigid body has (Izz > Ixx + Iyy) is converted as written, with a warning."""
    bodies, cables = _write(tmp_path, "R_X")
    text = bodies.read_text().replace("<Izz>0.002</Izz>", "<Izz>0.05</Izz>")
    bodies.write_text(text)
    with pytest.warns(CasprImportWarning, match=r"link 'second' .* break the triangle inequality"):
        import_caspr(bodies, cables, tmp_path / "out")


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("<mass>1.7</mass>", "<mass>1.7e9</mass>", r"<mass> \(line 8\): mass reaches 1\.7e\+09 kg"),
        (
            "<location>0.1 0.05 -0.2</location>",
            "<location>1e6 0 0</location>",
            r"<location> \(line \d+\): location reaches 1e\+06 m, beyond",
        ),
    ],
)
def test_unphysical_magnitudes_refused(tmp_path, old, new, match):
    bodies, cables = _bad_bodies(tmp_path, old, new)
    with pytest.raises(CasprFileError, match=match):
        import_caspr(bodies, cables, tmp_path / "out")


@pytest.mark.parametrize(
    ("fmin", "fmax", "match"),
    [
        ("-1", "60", r"f_min must be finite and >= 0"),
        ("70", "60", r"f_max must be >= f_min"),
        ("1", "1e9", r"beyond the 1e\+06 N"),
    ],
)
def test_bad_force_bounds_refused(tmp_path, fmin, fmax, match):
    bodies, cables = _write(tmp_path, "R_X")
    text = cables.read_text().replace(
        "<force_min>2.0</force_min><force_max>60</force_max>",
        f"<force_min>{fmin}</force_min><force_max>{fmax}</force_max>",
        1,
    )
    cables.write_text(text)
    with pytest.raises(CasprFileError, match=r"<properties> \(line \d+\): cable 'a': .*: " + match):
        import_caspr(bodies, cables, tmp_path / "out")


def test_awkward_names_survive_the_round_trip(tmp_path):
    """Link names that collide or are reserved, cable names with quotes and accents: the files
    still load, with every name kept (links made unique, cables as CASPR wrote them)."""
    bodies, _ = _write(tmp_path, "R_X")
    bodies.write_text(
        bodies.read_text()
        .replace('name="First Link"', 'name="Hand"')
        .replace('name="second"', 'name="hand!"')
    )
    cables = tmp_path / "names_cables.xml"
    cables.write_text(
        _cables(
            [
                ('câble "1"', "joint", [(0, "0.5 0.3 0.6"), (1, "0.04 0.02 0.2")]),
                ("back\\slash", "com", [(0, "-0.4 0.2 0.7"), (2, "0.02 -0.03 0.1")]),
            ]
        ).replace('"câble "1""', '"câble &quot;1&quot;"')
    )
    result = _quiet_import(bodies, cables, tmp_path / "out")
    robot = load_robot(result.urdf, result.cables)
    assert list(robot.cables.names) == ['câble "1"', "back\\slash"]
    names = {f.name for f in robot.model.frames}
    assert {"hand_2", "hand_3", "hand"} <= names  # both links renamed clear of the hand frame
    assert robot.hand_position(np.zeros(2)).shape == (3,)


def test_output_directory_that_is_a_file(tmp_path):
    from cdrr_pin.errors import OutputError

    bodies, cables = _write(tmp_path, "R_X")
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OutputError, match=r"file"):
        _quiet_import(bodies, cables, blocker)


def test_a_cable_the_loader_would_refuse_is_refused_before_writing(tmp_path):
    """A cable anchored at the point it pulls on: link 1's joint is at (0.1, 0.05, -0.2) in the
    base (its <parent><location>), so an anchor there and an attachment at that joint
    (ref="joint", location 0) have zero length. Before, the importer wrote the files and said
    so, and load_robot then refused them."""
    bodies, _ = _write(tmp_path, "R_X")
    path = tmp_path / "synthetic_cables.xml"
    zero = ("z", "joint", [(0, "0.1 0.05 -0.2"), (1, "0 0 0")])
    path.write_text(_cables([*SYNTHETIC_CABLES, zero]))
    with pytest.raises(
        CasprFileError,
        match=r"synthetic_cables\.xml: the converted model would be "
        r"refused when loaded \(synthetic\.cables\.toml: cable 'z', field 'anchor'",
    ):
        import_caspr(bodies, path, tmp_path / "out")
    assert not (tmp_path / "out").exists()  # nothing written for a refused model


def test_a_directory_or_fifo_given_as_a_caspr_file_is_named_as_such(tmp_path):
    """Before, a directory was 'CASPR bodies file not found (check the path)': it exists."""
    bodies, cables = _write(tmp_path, "R_X")
    with pytest.raises(CasprFileError, match=r"the CASPR bodies file given is a directory"):
        import_caspr(tmp_path, cables, tmp_path / "out")
    fifo = tmp_path / "cables.fifo"
    os.mkfifo(fifo)
    with pytest.raises(CasprFileError, match=r"the CASPR cables file given is not a regular file"):
        import_caspr(bodies, fifo, tmp_path / "out")
    assert not (tmp_path / "out").exists()
