"""Tests of parameter sweeps: parallel back-ends, failures, progress, store and resume, CLI."""

import csv
import importlib
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest

import ttbis_core as tt
from ttbis_core.sweep import executors, grid_points, parse_grid_spec, parse_value, sweep

GRID = {"speed": [10.0, 15.0, 20.0, 25.0, 30.0, 35.0], "bridge.length": [20.0, 30.0]}


@pytest.fixture(scope="module")
def base():
    """The fast 2-D moving-force case, shortened."""
    return tt.load_case("moving-force", {"duration": 1.0})


@pytest.fixture(scope="module")
def reference(base):
    """The sweep of GRID run serially in this process."""
    return sweep(base, GRID, map=map, progress=False)


def _store_rows(path):
    """The data rows of a store file, as dicts."""
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def _lazy_map(func, items):
    """A map-like callable that is neither the built-in map nor an executor's."""
    return (func(item) for item in items)


# --- parsing -----------------------------------------------------------------------------------


def test_parse_value():
    assert parse_value("true") is True
    assert parse_value("False") is False
    assert parse_value("3") == 3 and isinstance(parse_value("3"), int)
    assert parse_value("0.5") == 0.5
    assert parse_value("1e3") == 1000.0
    assert parse_value("newmark") == "newmark"


def test_parse_grid_spec():
    speeds = parse_grid_spec("2:150:1")
    assert len(speeds) == 149 and speeds[0] == 2 and speeds[-1] == 150
    assert all(isinstance(v, int) for v in speeds)
    assert parse_grid_spec("0.1:0.5:0.1") == [0.1, 0.2, 0.3, 0.4, 0.5]
    assert parse_grid_spec("0:1:0.3") == [0.0, 0.3, 0.6, 0.9]
    assert parse_grid_spec("true,false") == [True, False]
    assert parse_grid_spec("0.1,0.5,1") == [0.1, 0.5, 1]
    for bad in ("1:x:1", "1:2", "5:1:1", "1:5:0", "1,,2"):
        with pytest.raises(tt.TTBISError):
            parse_grid_spec(bad)


def test_grid_points():
    points = grid_points({"a": [1, 2], "b": np.array([0.5, 1.5]), "c": "x"})
    assert points[:2] == [{"a": 1, "b": 0.5, "c": "x"}, {"a": 1, "b": 1.5, "c": "x"}]
    assert len(points) == 4 and type(points[0]["b"]) is float
    assert grid_points([{"speed": 1.0}, {"dt": 0.1}]) == [{"speed": 1.0}, {"dt": 0.1}]
    with pytest.raises(tt.TTBISError):
        grid_points(42)


# --- the table -----------------------------------------------------------------------------------


def test_table_layout(reference):
    assert len(reference) == 12
    assert list(reference.columns[:2]) == ["speed", "bridge.length"]
    assert list(reference.columns[-4:]) == ["status", "warnings", "hash", "version"]
    assert (reference["warnings"] == "").all()
    assert "peak.bridge.mid" in reference and "time.bridge.mid" in reference
    assert (reference["status"] == "ok").all()
    assert reference["hash"].is_unique and (reference["version"] == tt.__version__).all()
    assert reference["speed"].tolist() == [s for s in GRID["speed"] for _ in range(2)]
    assert reference["peak.bridge.mid"].gt(0).all()


def test_same_table_on_every_backend(base, reference):
    from dask.distributed import Client, LocalCluster

    assert_equal = pd.testing.assert_frame_equal
    assert_equal(sweep(base, GRID, progress=False), reference)
    assert_equal(sweep(base, GRID, map=_lazy_map, progress=False), reference)
    cluster = LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    )
    with cluster, Client(cluster) as client:
        assert_equal(sweep(base, GRID, map=client.get_executor().map, progress=False), reference)


def test_outputs_patterns(base):
    table = sweep(base, {"speed": [20.0]}, map=map, outputs=["bridge.mid"], progress=False)
    assert [c for c in table if c.startswith(("peak.", "time."))] == [
        "peak.bridge.mid",
        "time.bridge.mid",
    ]
    table = sweep(base, {"speed": [20.0]}, map=map, outputs="bridge.*", progress=False)
    picked = [c for c in table if c.startswith("peak.")]
    assert "peak.bridge.mid" in picked and all(c.startswith("peak.bridge.") for c in picked)
    with pytest.warns(UserWarning, match="nothing.here"):
        sweep(base, {"speed": [20.0]}, map=map, outputs="nothing.here", progress=False)


def test_failures_are_recorded(base):
    grid = [{"speed": 20.0}, {"speed": -5.0}, {"dt": 1.0}, {"speed": 30.0}]
    table = sweep(base, grid, map=2, progress=False)
    assert table["status"].tolist()[0] == "ok" and table["status"].tolist()[3] == "ok"
    assert table["status"][1].startswith("error: ") and "speed" in table["status"][1]
    assert table["status"][2].startswith("error: ") and "dt" in table["status"][2]
    assert table.loc[[1, 2], "peak.bridge.mid"].isna().all()
    assert table.loc[[0, 3], "peak.bridge.mid"].notna().all()


def test_run_warnings_are_collected(capfd):
    paper = tt.load_case("paper", {"duration": 0.3})
    with pytest.warns(UserWarning, match="1 of 2 runs gave warnings"):
        table = sweep(paper, {"speed": [20.0, 100.0]}, map=map, progress=False)
    assert (table["status"] == "ok").all()
    assert table["warnings"][0] == "" and "ContactLossWarning" in table["warnings"][1]
    assert capfd.readouterr().err == ""


def test_unknown_parameter_name_is_refused(base):
    with pytest.raises(tt.TTBISError, match="sped"):
        sweep(base, {"sped": [10.0, 20.0]}, map=map, progress=False)


def test_progress_changes_nothing(base, reference, capfd):
    quiet = sweep(base, GRID, map=map, progress=False)
    assert capfd.readouterr().err == ""
    loud = sweep(base, GRID, map=map, progress=True)
    assert "12/12" in capfd.readouterr().err
    pd.testing.assert_frame_equal(quiet, reference)
    pd.testing.assert_frame_equal(loud, reference)


def test_history_points(base, tmp_path):
    store = tmp_path / "store.csv"
    first = sweep(
        base, {"speed": [20.0, 30.0]}, map=map, progress=False, store=store, history_points=25
    )
    again = sweep(
        base, {"speed": [20.0, 30.0]}, map=map, progress=False, store=store, history_points=25
    )
    assert 0 < len(first["history"][0]) <= 25 and "bridge.mid" in first["history"][0]
    for one, two in zip(first["history"], again["history"], strict=True):
        pd.testing.assert_frame_equal(one, two)


# --- store and resume ----------------------------------------------------------------------------

KILLED_SCRIPT = """
import sys, time
import ttbis_core as tt
from ttbis_core.sweep import sweep

def slow_map(func, tasks):
    for task in tasks:
        time.sleep(0.1)
        yield func(task)

base = tt.load_case("moving-force", {{"duration": 1.0}})
sweep(base, {grid!r}, map=slow_map, progress=False, store=sys.argv[1])
"""


def _run_until_rows(script, store, rows, timeout=60.0):
    """Start a sweep in a subprocess and SIGKILL it once the store has ``rows`` data rows."""
    proc = subprocess.Popen([sys.executable, "-c", script, str(store)], start_new_session=True)
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if store.exists() and store.read_text().count("\n") > rows:
                break
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    return proc.returncode


def test_resume_after_kill(base, reference, tmp_path):
    store = tmp_path / "store.csv"
    returncode = _run_until_rows(KILLED_SCRIPT.format(grid=GRID), store, rows=3)
    assert returncode == -signal.SIGKILL
    stored = len(_store_rows(store))
    assert 3 <= stored < 12
    with open(store, "a", encoding="utf-8") as handle:  # a line cut short by a crash
        handle.write("35.0,30.0,0.00")
    ran = []

    def counting_map(func, tasks):
        ran.extend(tasks)
        return map(func, tasks)

    resumed = sweep(base, GRID, map=counting_map, progress=False, store=store)
    pd.testing.assert_frame_equal(resumed, reference)
    assert len(ran) == 12 - stored
    rows = _store_rows(store)
    assert [row["hash"] for row in rows] == reference["hash"].tolist()
    again = sweep(base, GRID, map=counting_map, progress=False, store=store)
    pd.testing.assert_frame_equal(again, reference)
    assert len(ran) == 12 - stored


def test_store_refuses_foreign_csv(base, tmp_path):
    path = tmp_path / "other.csv"
    path.write_text("a,b\n1,2\n")
    with pytest.raises(tt.TTBISError, match="not a sweep store"):
        sweep(base, {"speed": [20.0]}, map=map, progress=False, store=path)
    assert path.read_text() == "a,b\n1,2\n"


POISON_MODULE = """
import os

def run(task):
    index, value = task
    if value == "die":
        os._exit(3)
    return index, value
"""


def test_dead_worker_is_retried_once_then_recorded(tmp_path, monkeypatch):
    (tmp_path / "sweep_poison.py").write_text(textwrap.dedent(POISON_MODULE))
    monkeypatch.syspath_prepend(str(tmp_path))
    poison = importlib.import_module("sweep_poison")
    values = ["a", "b", "die", "c", "d", "e", "f"]
    done = {}
    executors.run_pool(
        poison.run, list(enumerate(values)), 2, lambda i, out: done.setdefault(i, out)
    )
    assert sorted(done) == list(range(len(values)))
    assert done[2].status == "error: worker died"
    assert [done[i] for i in (0, 1, 3, 4, 5, 6)] == ["a", "b", "c", "d", "e", "f"]


# --- command line --------------------------------------------------------------------------------


def _cli(*args, cwd):
    """Run ``python -m ttbis_core`` with arguments."""
    command = [sys.executable, "-m", "ttbis_core", *args]
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=120)


def test_cli_smoke(tmp_path):
    out = tmp_path / "X.csv"
    args = ["sweep", "--case", "moving-force", "--grid", "speed=10:30:10"]
    args += ["--out", str(out), "--no-progress"]
    for _ in range(2):  # the second call finds every row in the store
        done = _cli(*args, cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        rows = _store_rows(out)
        assert [float(row["speed"]) for row in rows] == [10.0, 20.0, 30.0]
        assert all(row["status"] == "ok" for row in rows)


def test_cli_paper(tmp_path):
    out = tmp_path / "paper.csv"
    args = ["sweep", "--set", "duration=0.3", "--grid", "speed=20,100"]
    args += ["--grid", "with_track=true,false", "--out", str(out), "--no-progress"]
    done = _cli(*args, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rows = _store_rows(out)
    assert [(row["speed"], row["with_track"]) for row in rows] == [
        ("20", "True"),
        ("20", "False"),
        ("100", "True"),
        ("100", "False"),
    ]
    assert all(row["status"] == "ok" for row in rows) and "peak.car0.bounce" in rows[0]
    assert done.stderr.strip().splitlines() == [
        "warning: UserWarning: 2 of 4 runs gave warnings (see the warnings column)"
    ]


def test_cli_records_a_point_that_cannot_fit(tmp_path):
    """duration = 1e9 s would need 4e12 steps: refused before the sweep starts, the rest runs."""
    out = tmp_path / "big.csv"
    args = ["sweep", "--case", "moving-force", "--grid", "duration=1,1e9"]
    done = _cli(*args, "--out", str(out), "--no-progress", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    rows = _store_rows(out)
    assert [row["status"][:28] for row in rows] == ["ok", "error: duration = 1e+09 s at"]
    assert rows[0]["peak.bridge.mid"] != "" and rows[1]["peak.bridge.mid"] == ""
    assert "1 of 2 runs failed" in done.stderr


def test_cli_bad_grid_spec(tmp_path):
    done = _cli("sweep", "--case", "moving-force", "--grid", "speed=10:x:10", cwd=tmp_path)
    assert done.returncode != 0
    assert len(done.stderr.strip().splitlines()) == 1 and "speed" in done.stderr


def test_unknown_parameter_name_gets_a_suggestion(base):
    with pytest.raises(tt.ParameterError, match="did you mean 'speed'"):
        sweep(base, [{"speed": 10.0}, {"sped": 20.0}], map=map, progress=False)


def test_store_drops_a_last_line_that_is_not_utf8(base, tmp_path):
    store = tmp_path / "store.csv"
    grid = {"speed": [20.0, 30.0]}
    first = sweep(base, grid, map=map, progress=False, store=store)
    clean = store.read_bytes()
    with open(store, "ab") as handle:  # a crash that left bytes of another encoding
        handle.write(b"35.0,\xff\xfe\x00,ok\n")
    ran = []

    def counting_map(func, tasks):
        ran.extend(tasks)
        return map(func, tasks)

    again = sweep(base, grid, map=counting_map, progress=False, store=store)
    pd.testing.assert_frame_equal(again, first)
    assert ran == [] and store.read_bytes() == clean


def test_store_skips_an_unreadable_row_inside(base, tmp_path):
    store = tmp_path / "store.csv"
    grid = {"speed": [20.0, 30.0]}
    first = sweep(base, grid, map=map, progress=False, store=store)
    header, *rows = store.read_bytes().splitlines(keepends=True)
    store.write_bytes(header + rows[0] + b"\xff\xfe garbage\n" + rows[1])
    again = sweep(base, {"speed": [20.0, 30.0, 25.0]}, map=map, progress=False, store=store)
    pd.testing.assert_frame_equal(again.iloc[:2], first)
    assert [row["speed"] for row in _store_rows(store)] == ["20.0", "30.0", "25.0"]


def test_store_refuses_a_file_without_a_readable_header(base, tmp_path):
    path = tmp_path / "binary.csv"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    with pytest.raises(tt.TTBISError, match="not a sweep store"):
        sweep(base, {"speed": [20.0]}, map=map, progress=False, store=path)
    assert path.read_bytes() == b"\x89PNG\r\n\x1a\n\xff\xfe"
