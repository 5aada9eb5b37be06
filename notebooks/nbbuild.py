"""Shared machinery of the notebook builders: build, execute, strip, write.

The notebooks are stored without outputs and without widget state. Their
paper-vs-ours tables are shown for reading; the numbers are guarded by the pytest
regression tests (``tests/test_regression_studies.py``), with explicit tolerances.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import time
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from ttbis_core.figures import execute_notebook as execute

HERE = Path(__file__).resolve().parent


def md(text):
    """A markdown cell."""
    return new_markdown_cell(text.strip("\n"))


def code(text):
    """A code cell."""
    return new_code_cell(text.strip("\n"))


def checked(text):
    """A code cell with a paper-vs-ours table (guarded by the regression tests, not nbval)."""
    return code(text)


def build(cells):
    """A notebook of ``cells`` with stable cell ids (so rebuilding changes nothing in git)."""
    for index, cell in enumerate(cells):
        digest = hashlib.sha1(f"{index}:{cell.source}".encode()).hexdigest()
        cell.id = digest[:8]
    nb = new_notebook(cells=cells)
    nb.metadata = {
        "kernelspec": {
            "display_name": "Python 3 (ipykernel)",
            "language": "python",
            "name": "python3",
        },
        "language_info": {"name": "python"},
    }
    return nb


def strip(nb):
    """No widget state, no outputs, no execution counts."""
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    return nb


def main(notebooks, description, argv=None):
    """Command line of a builder: write (and with ``--execute`` run) its notebooks."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--execute", action="store_true", help="run and keep the checked outputs")
    parser.add_argument("--out", type=Path, default=HERE, help="folder to write to")
    parser.add_argument("names", nargs="*", help="notebook file names (default: all)")
    args = parser.parse_args(argv)
    for name in args.names or notebooks:
        path = HERE / name
        nb = build(notebooks[name])
        if args.execute:
            start = time.perf_counter()
            nb = execute(nb, path)
            print(f"ran {name} in {time.perf_counter() - start:.0f} s", file=sys.stderr)
        nbformat.validate(nb)
        nbformat.write(strip(nb), args.out / name)
        print(f"wrote {name}", file=sys.stderr)
