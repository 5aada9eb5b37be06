"""Every notebook is a pair: its percent script (the source) and its .ipynb (what nbval runs).

Fast checks, nothing is executed: each ``notebooks/NN_name.ipynb`` has its script
``NN_name.py`` and each script its notebook, both hold the same cells (types and sources),
and the ``.ipynb`` stores no outputs, execution counts or widget state. After editing a
script, bring its notebook up to date with::

    jupytext --update --to ipynb notebooks/*.py

The self-tests at the end check that each kind of disagreement is caught.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import jupytext
import nbformat
import pytest

from ttbis_core import figures
from ttbis_core.errors import TTBISError

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
SYNC = "jupytext --update --to ipynb notebooks/*.py"
STRIP = "jupyter nbconvert --clear-output --inplace notebooks/NN_name.ipynb"
IPYNB = sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))
SCRIPTS = sorted(NOTEBOOKS.glob("*.py"))


def cells(notebook):
    """``[(cell type, source)]`` of a notebook node."""
    return [(cell.cell_type, cell.source) for cell in notebook.cells]


def disagreement(path):
    """What differs between ``path`` (.ipynb) and its script, or None when they agree."""
    script = path.with_suffix(".py")
    if not script.is_file():
        return f"{path.name} has no script {script.name}"
    stored = cells(nbformat.read(path, as_version=4))
    source = cells(jupytext.read(script, fmt="py:percent"))
    if len(stored) != len(source):
        return f"{path.name} has {len(stored)} cells, {script.name} {len(source)}; run: {SYNC}"
    for index, (a, b) in enumerate(zip(stored, source, strict=True)):
        if a != b:
            return (
                f"cell {index} of {path.name} differs from {script.name}:\n"
                f"--- ipynb ({a[0]})\n{a[1]}\n--- script ({b[0]})\n{b[1]}\n"
                f"The script is the source; run: {SYNC}"
            )
    return None


def stored_state(path):
    """Outputs, execution counts and widget state stored in ``path``: a list of findings."""
    nb = nbformat.read(path, as_version=4)
    found = []
    if "widgets" in nb.metadata:
        found.append("widget state (metadata.widgets)")
    for index, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        if cell.get("outputs"):
            found.append(f"cell {index}: {len(cell.outputs)} outputs")
        if cell.get("execution_count") is not None:
            found.append(f"cell {index}: execution count {cell.execution_count}")
        if "execution" in cell.metadata:
            found.append(f"cell {index}: execution timing (metadata.execution)")
    return found


def test_there_are_notebooks():
    assert len(IPYNB) >= 8, IPYNB


def test_pairing_is_configured():
    """The pairing that ``jupytext --sync`` and JupyterLab's jupytext use."""
    config = tomllib.loads((NOTEBOOKS / "jupytext.toml").read_text())
    assert config["formats"] == "ipynb,py:percent"


@pytest.mark.parametrize("path", IPYNB, ids=lambda p: p.stem)
def test_notebook_agrees_with_its_script(path):
    problem = disagreement(path)
    assert problem is None, problem


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_script_has_its_notebook(script):
    """A script in ``notebooks/`` is a notebook's source: its .ipynb must exist (nbval runs it)."""
    create = f"jupytext --to ipynb --set-kernel python3 notebooks/{script.name}"
    assert script.with_suffix(".ipynb").is_file(), f"{script.name} has no notebook; run: {create}"


@pytest.mark.parametrize("path", IPYNB, ids=lambda p: p.stem)
def test_notebook_stores_no_outputs(path):
    found = stored_state(path)
    assert not found, (
        f"{path.name} stores {'; '.join(found)}; the notebooks are stored without them. "
        f"Clear them: {STRIP} (or in JupyterLab: Edit > Clear Outputs of All Cells, then "
        "save; widget state is saved only with Settings > Save Widget State Automatically)"
    )


@pytest.mark.parametrize("path", IPYNB, ids=lambda p: p.stem)
def test_notebook_names_its_kernel(path):
    """nbval starts the kernel the notebook names (the scripts carry no metadata header)."""
    kernel = nbformat.read(path, as_version=4).metadata.get("kernelspec", {}).get("name")
    assert kernel == "python3", (
        f"{path.name}: kernel {kernel!r}; run: jupytext --set-kernel python3 {path}"
    )


def test_scripts_are_formatted():
    """The scripts are code: ``ruff format`` leaves them unchanged (``ruff check`` lints them)."""
    pytest.importorskip("ruff")
    done = subprocess.run(
        [sys.executable, "-m", "ruff", "format", "--check", "--diff", *map(str, SCRIPTS)],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_figures_finds_the_same_pairs_in_sync():
    """``python -m ttbis_core figures`` runs these notebooks after the same check."""
    assert figures.notebooks(ROOT) == IPYNB
    assert figures.out_of_sync(IPYNB) == {}


def test_figures_outside_a_checkout_says_the_notebooks_are_not_installed(tmp_path):
    assert figures.repository([tmp_path]) is None
    with pytest.raises(TTBISError, match="not part of the installed package"):
        figures.notebooks(tmp_path)


# --------------------------------------------------------------------------- self-tests


@pytest.fixture
def pair(tmp_path):
    """A copy of notebook 00 and its script; returns the .ipynb's path."""
    for suffix in (".ipynb", ".py"):
        shutil.copy2(IPYNB[0].with_suffix(suffix), tmp_path / IPYNB[0].with_suffix(suffix).name)
    return tmp_path / IPYNB[0].name


def _edit(path, change):
    """Apply ``change`` to the JSON of ``path`` (a notebook) in place."""
    nb = json.loads(path.read_text())
    change(nb)
    path.write_text(json.dumps(nb, indent=1))


def _first_code(nb):
    return next(c for c in nb["cells"] if c["cell_type"] == "code")


def test_self_a_copy_agrees(pair):
    assert disagreement(pair) is None
    assert stored_state(pair) == []
    assert figures.out_of_sync([pair]) == {}


def test_self_an_edited_script_is_caught(pair):
    script = pair.with_suffix(".py")
    script.write_text(script.read_text().replace("session = notebook.setup()", "session = 1"))
    assert "cell 1 of" in disagreement(pair)
    assert "cell 1 differs" in figures.out_of_sync([pair])[pair.name]


def test_self_an_extra_cell_is_caught(pair):
    script = pair.with_suffix(".py")
    script.write_text(script.read_text() + "\n# %%\nx = 1\n")
    assert "cells" in disagreement(pair)


def test_self_a_missing_script_is_caught(pair):
    pair.with_suffix(".py").unlink()
    assert "has no script" in disagreement(pair)
    assert "missing" in figures.out_of_sync([pair])[pair.name]


@pytest.mark.parametrize(
    "change, finding",
    [
        (lambda nb: _first_code(nb).update(execution_count=3), "execution count 3"),
        (
            lambda nb: _first_code(nb).update(
                outputs=[{"output_type": "stream", "name": "stdout", "text": "hi\n"}]
            ),
            "1 outputs",
        ),
        (lambda nb: nb["metadata"].update(widgets={"state": {}}), "widget state"),
        (lambda nb: _first_code(nb)["metadata"].update(execution={}), "execution timing"),
    ],
    ids=["execution-count", "outputs", "widgets", "timing"],
)
def test_self_stored_state_is_caught(pair, change, finding):
    _edit(pair, change)
    assert any(finding in text for text in stored_state(pair)), stored_state(pair)
    assert disagreement(pair) is None  # the cells themselves still agree
