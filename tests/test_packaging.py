"""The non-editable install ships every package of the source tree.

CI installs the project from the clone (not editable), so a package folder that
``[tool.setuptools] packages`` does not list is missing from the install: the import
fails only there (it happened with ``cdrr_pin.allocation._kernels`` and
``cdrr_pin.patient``). This compares the list with the folders that hold an
``__init__.py``, read independently from the checkout.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]


def test_every_package_folder_is_listed() -> None:
    pyproject = ROOT / "pyproject.toml"
    if not pyproject.is_file():
        pytest.skip("not run from a checkout")
    listed = set(tomllib.loads(pyproject.read_text())["tool"]["setuptools"]["packages"])
    found = {
        ".".join(init.parent.relative_to(ROOT).parts)
        for init in (ROOT / "cdrr_pin").rglob("__init__.py")
    }
    missing = sorted(found - listed)
    assert not missing, f"add to [tool.setuptools] packages in pyproject.toml: {missing}"
    # mapped packages (cdrr_pin.robots -> urdf/) and data-only ones need no __init__.py
    stale = sorted(
        name
        for name in listed - found
        if not (ROOT / Path(*name.split("."))).is_dir()
        and name not in tomllib.loads(pyproject.read_text())["tool"]["setuptools"]["package-dir"]
    )
    assert not stale, f"listed in pyproject.toml but no such folder: {stale}"


def test_every_data_folder_is_listed() -> None:
    """A folder of data files inside the package (``cdrr_pin/caspr/models/``) is importable
    for Python (a namespace package, its name being an identifier): setuptools warns "Package
    would be ignored" at every ``pip install .`` unless ``packages`` lists it, with its files
    in package-data under its own name."""
    pyproject = ROOT / "pyproject.toml"
    if not pyproject.is_file():
        pytest.skip("not run from a checkout")
    config = tomllib.loads(pyproject.read_text())["tool"]["setuptools"]
    parts = [d.relative_to(ROOT).parts for d in (ROOT / "cdrr_pin").rglob("*") if d.is_dir()]
    folders = {
        ".".join(rel)
        for rel in parts
        if all(part.isidentifier() and part != "__pycache__" for part in rel)
        and any(f.is_file() for f in ROOT.joinpath(*rel).iterdir())
    }
    missing = sorted(folders - set(config["packages"]))
    assert not missing, f"add to [tool.setuptools] packages in pyproject.toml: {missing}"
    nested = sorted(
        f"{name}: {pattern}"
        for name, patterns in config["package-data"].items()
        for pattern in patterns
        if "/" in pattern
    )
    assert not nested, f"give the folder its own package-data entry: {nested}"


def test_tests_import_their_helpers_as_ci_does() -> None:
    """tests/ is not a package: pytest puts tests/ itself on sys.path (rootdir-relative
    ``tests.`` imports resolve only from a checkout on sys.path, not in CI's installed run)."""
    bad = [
        f"{path.name}:{number}"
        for path in sorted((ROOT / "tests").glob("*.py"))
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if line.lstrip().startswith(("from tests.", "import tests."))
    ]
    assert not bad, f"import the helper module by its own name (from sim_helpers import ...): {bad}"
