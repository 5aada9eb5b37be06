"""Saving figures under stable names, and regenerating all of them headless.

The notebooks are not part of the installed package: they live in ``notebooks/`` of a
checkout of the repository, each as a pair of a percent script ``NN_name.py`` (the source
that is edited) and ``NN_name.ipynb`` (stored without outputs; what the tests run).
:func:`regenerate` checks that every pair agrees, then runs the ``.ipynb`` files top to
bottom on fresh kernels; their cells write the figures through :func:`save_figure`.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from .errors import TTBISError

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from nbformat import NotebookNode

PACKAGE_PARENT = Path(__file__).resolve().parent.parent
"""The folder holding the imported package: the checkout's root in an editable install."""

PATTERN = "[0-9][0-9]_*.ipynb"
"""The numbered notebooks."""

SYNC = "jupytext --update --to ipynb notebooks/*.py"
"""The command that brings the ``.ipynb`` files up to date with their scripts."""


def repository(candidates: Iterable[str | os.PathLike] | None = None) -> Path | None:
    """The root of the checkout whose notebooks are to be run, or None.

    Parameters
    ----------
    candidates : list of path-like, optional
        Folders to try, in order (default: the folder holding the imported package, as in
        an editable install or a run from the checkout, then the current directory).

    Returns
    -------
    pathlib.Path or None
        The first candidate with ``pyproject.toml`` and numbered notebooks in ``notebooks/``.
    """
    if candidates is None:
        candidates = [PACKAGE_PARENT, Path.cwd()]
    for folder in map(Path, candidates):
        if (folder / "pyproject.toml").is_file() and any((folder / "notebooks").glob(PATTERN)):
            return folder.resolve()
    return None


def figures_dir() -> Path:
    """The folder :func:`save_figure` writes to.

    Returns
    -------
    pathlib.Path
        ``TTBIS_FIGURES`` if set (``python -m ttbis_core figures`` sets it for its kernels),
        else ``figures/`` of the checkout the package is imported from, else ``figures/`` of
        the current directory. It may not exist yet.
    """
    if os.environ.get("TTBIS_FIGURES"):
        return Path(os.environ["TTBIS_FIGURES"])
    root = repository([PACKAGE_PARENT])
    return (root if root is not None else Path.cwd()) / "figures"


def save_figure(fig: Figure, name: str) -> None:
    """Write ``fig`` to ``<figures>/<name>.png`` (a stable name, e.g. ``fig10_car_body``).

    The folder is :func:`figures_dir`, created if missing. Returns None, so that a notebook
    cell ending with this call shows the figure and nothing else.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, saved at 110 dpi without the software tag (stable files).
    name : str
        The file's name without ``.png``.
    """
    folder = figures_dir()
    folder.mkdir(parents=True, exist_ok=True)
    fig.savefig(folder / f"{name}.png", dpi=110, bbox_inches="tight", metadata={"Software": None})


def notebooks(root: str | os.PathLike | None = None) -> list[Path]:
    """The numbered notebooks of a checkout, in order.

    Parameters
    ----------
    root : path-like, optional
        The checkout's root (default: :func:`repository`).

    Returns
    -------
    list of pathlib.Path
        The ``notebooks/NN_*.ipynb`` files, sorted by name.

    Raises
    ------
    TTBISError
        When no checkout is found: the notebooks are not in the installed package.
    """
    root = Path(root) if root is not None else repository()
    found = sorted((root / "notebooks").glob(PATTERN)) if root is not None else []
    if not found:
        where = (
            f"in {root / 'notebooks'}"
            if root is not None
            else f"next to the package ({PACKAGE_PARENT}) nor in the current directory"
        )
        raise TTBISError(
            f"no notebooks found {where}: the notebooks are not part of the installed "
            "package; run this command in a checkout of the ttbis repository (the folder "
            "holding notebooks/ and pyproject.toml)"
        )
    return found


def out_of_sync(paths: Iterable[Path]) -> dict[str, str]:
    """The notebooks whose cells differ from their percent scripts, with the reason.

    Parameters
    ----------
    paths : list of pathlib.Path
        ``.ipynb`` files, each next to its script ``.py``.

    Returns
    -------
    dict
        ``{notebook file name: reason}``, empty when every pair agrees.
    """
    try:
        import jupytext
        import nbformat
    except ImportError as exc:
        raise TTBISError(
            f"checking the notebooks against their scripts needs jupytext ({exc}); "
            "install the pinned environment: python -m pip install -r environment.txt"
        ) from None
    problems = {}
    for path in paths:
        script = path.with_suffix(".py")
        if not script.is_file():
            problems[path.name] = f"its script {script.name} is missing"
            continue
        cells = [(c.cell_type, c.source) for c in nbformat.read(path, as_version=4).cells]
        source = [(c.cell_type, c.source) for c in jupytext.read(script, fmt="py:percent").cells]
        if len(cells) != len(source):
            problems[path.name] = f"{len(cells)} cells, {script.name} has {len(source)}"
        elif cells != source:
            first = next(i for i, (a, b) in enumerate(zip(cells, source, strict=True)) if a != b)
            problems[path.name] = f"cell {first} differs from {script.name}"
    return problems


def execute_notebook(
    nb: NotebookNode, path: Path, timeout: float = 1200, env: Mapping[str, str] | None = None
) -> NotebookNode:
    """Run the notebook as the tests do (test mode, no display), cell by cell.

    A plain blocking kernel client, not nbclient: nbclient can stall on cells that display
    widgets (jupyter/nbclient#312). Outputs are not kept (the notebooks are stored without
    them); a failing cell raises with its traceback.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    path : pathlib.Path
        Its file; the kernel runs in its folder.
    timeout : float
        Seconds allowed per cell.
    env : dict, optional
        Extra environment variables of the kernel.

    Returns
    -------
    nbformat.NotebookNode
        ``nb`` itself, unchanged.

    Raises
    ------
    RuntimeError
        When a cell fails, with its traceback.
    """
    from jupyter_client.manager import start_new_kernel

    env = {**os.environ, **(env or {})}
    env["TTBIS_TEST"] = env.get("TTBIS_TEST", "1")
    env["MPLBACKEND"] = env.get("MPLBACKEND", "Agg")
    km, kc = start_new_kernel(kernel_name="python3", cwd=str(path.parent), env=env)
    try:
        for index, cell in enumerate(nb.cells):
            if cell.cell_type != "code":
                continue
            first = cell.source.splitlines()[0][:60] if cell.source else ""
            print(f"  {path.name} cell {index}: {first}", file=sys.stderr, flush=True)
            reply = kc.execute_interactive(
                cell.source, output_hook=lambda msg: None, timeout=timeout
            )
            content = reply["content"]
            if content["status"] != "ok":
                trace = "\n".join(content.get("traceback", []))
                raise RuntimeError(f"{path.name} cell {index} failed:\n{trace}")
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
    return nb


def regenerate(
    paths: Iterable[str | os.PathLike] | None = None,
    out: str | os.PathLike = "figures",
    timeout: float = 3600,
    log: Callable[[str], object] = print,
) -> list[Path]:
    """Run the notebooks top to bottom on fresh kernels; their cells write the figures.

    Parameters
    ----------
    paths : list of path-like, optional
        ``.ipynb`` files (default: every numbered notebook of the checkout, :func:`notebooks`).
    out : path-like
        Folder for the figures, relative to the current directory (default ``figures``);
        created if missing.
    timeout : float
        Seconds allowed per cell.
    log : callable
        Receives the progress lines.

    Returns
    -------
    list of pathlib.Path
        The figures written.

    Raises
    ------
    TTBISError
        No notebooks found, a notebook that differs from its script (run :data:`SYNC`), or
        an output folder that cannot be written; all before any notebook runs.
    """
    import nbformat

    paths = [Path(p).resolve() for p in paths] if paths else notebooks()
    problems = out_of_sync(paths)
    if problems:
        listed = "; ".join(f"{name}: {why}" for name, why in problems.items())
        raise TTBISError(f"notebooks out of sync with their scripts ({listed}); run: {SYNC}")
    folder = Path(out).resolve()
    if folder.exists() and not folder.is_dir():
        raise TTBISError(f"--out {out}: cannot write: it is not a directory")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise TTBISError(f"--out {out}: cannot write: {exc.strerror}") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise TTBISError(f"--out {out}: cannot write: no permission to create files in it")
    start = time.time()
    for path in paths:
        log(f"running {path.name}")
        notebook = nbformat.read(path, as_version=4)
        execute_notebook(notebook, path, timeout=timeout, env={"TTBIS_FIGURES": str(folder)})
    written = sorted(p for p in folder.glob("*.png") if p.stat().st_mtime >= start)
    log(f"wrote {len(written)} figure{'' if len(written) == 1 else 's'} into {folder}")
    return written
