"""The command line: ``python -m ttbis_core run`` output and its user errors."""

import argparse
import csv
import errno
import importlib
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import ttbis_core as tt
from ttbis_core import cli
from ttbis_core.cases import CASES, DATA_DIR


def _cli(command, *extra, cwd=None):
    """Run ``python -m ttbis_core`` with the words of ``command`` and ``extra`` arguments."""
    return subprocess.run(
        [sys.executable, "-m", "ttbis_core", *command.split(), *extra],
        capture_output=True,
        text=True,
        timeout=180,
        cwd=cwd,
    )


def _printed_peaks(stdout):
    """``name value`` lines -> {name: value}."""
    out = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) == 2:
            try:
                out[parts[0]] = float(parts[1])
            except ValueError:
                pass
    return out


def test_run_writes_csv_and_prints_peaks(tmp_path):
    out = tmp_path / "run.csv"
    proc = _cli(
        "run --case moving-force --set speed=20 --set duration=0.5 --out", str(out), cwd=tmp_path
    )
    assert proc.returncode == 0, proc.stderr
    header = out.read_text(encoding="utf-8").splitlines()[0].split(",")
    assert header[0] == "time"
    frame = pd.read_csv(out, index_col="time")
    sc = tt.load_case("moving-force", {"speed": 20.0, "duration": 0.5})
    expected = tt.simulate(sc)
    assert list(frame.columns) == list(expected.frame.columns)
    np.testing.assert_allclose(frame.index, expected.frame.index, rtol=0, atol=1e-12)
    np.testing.assert_allclose(frame["bridge.mid"], expected.frame["bridge.mid"], rtol=1e-9)
    printed = _printed_peaks(proc.stdout)
    assert set(printed) == set(expected.peaks().index)
    # printed with six decimals
    assert printed["bridge.mid"] == pytest.approx(expected.peaks()["bridge.mid"], abs=5.1e-7)
    assert printed["contact.1"] == pytest.approx(expected.peaks()["contact.1"], rel=1e-9)


def test_run_paper_case_without_track(tmp_path):
    out = tmp_path / "tbi.csv"
    proc = _cli(
        "run --case paper --set with_track=false --set duration=0.2 --out", str(out), cwd=tmp_path
    )
    assert proc.returncode == 0, proc.stderr
    frame = pd.read_csv(out, index_col="time")
    assert "bridge.right.mid" in frame and "rail.right.mid" not in frame
    assert frame.index[-1] == pytest.approx(0.2)
    assert "car0.bounce" in _printed_peaks(proc.stdout)


@pytest.mark.parametrize(
    ("setting", "expected"),
    [
        ("speeed=50", "speeed"),
        ("speed=-5", "speed"),
        ("with_track=maybe", "with_track"),
        ("speed", "NAME=VALUE"),
        ("dt=0.5", "stability limit"),
    ],
)
def test_bad_set_prints_one_line_and_fails(tmp_path, setting, expected):
    out = tmp_path / "never.csv"
    proc = _cli(
        "run --case paper --set duration=0.1 --set", setting, "--out", str(out), cwd=tmp_path
    )
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert expected in lines[0]
    assert "Traceback" not in proc.stderr + proc.stdout
    assert not out.exists()


def test_unknown_case_fails_cleanly(tmp_path):
    proc = _cli("run --case nope", cwd=tmp_path)
    assert proc.returncode != 0
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "paper" in proc.stderr and "Traceback" not in proc.stderr


# --------------------------------------------------------------------------- in-process helpers
@pytest.fixture
def no_computation(monkeypatch):
    """Make any simulation, modal analysis or sweep fail the test: errors must come first."""

    def forbidden(*args, **kwargs):
        raise AssertionError("computed before the error was found")

    for module, name in (("simulate", "simulate"), ("modes", "bridge_modes"), ("sweep", "sweep")):
        monkeypatch.setattr(importlib.import_module(f"ttbis_core.{module}"), name, forbidden)


def _main(capsys, *argv):
    """``cli.main`` in this process: (status, stdout, stderr lines)."""
    status = cli.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err.strip().splitlines()


SUBCOMMANDS = ["run", "modes", "params", "sweep"]


# --------------------------------------------------------------------------- NAME=VALUE options
@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_a_parameter_set_twice_is_refused_by_every_subcommand(capsys, no_computation, command):
    status, _, err = _main(capsys, command, "--set", "speed=50", "--set", "speed=60")
    assert status == 2 and len(err) == 1, err
    assert "speed" in err[0] and "speed=50" in err[0] and "speed=60" in err[0], err[0]


def test_a_grid_set_twice_is_refused_naming_both(capsys, no_computation):
    status, _, err = _main(capsys, "sweep", "--grid", "speed=10,20", "--grid", "speed=30")
    assert status == 2 and len(err) == 1
    assert "speed=10,20" in err[0] and "speed=30" in err[0]


def test_one_parser_for_name_value_options():
    assert cli.parse_assignments(["speed=50", " with_track = false ", "method=newmark"]) == {
        "speed": 50,
        "with_track": False,
        "method": "newmark",
    }
    with pytest.raises(tt.TTBISError, match="expected NAME=VALUE"):
        cli.parse_assignments(["=5"])
    with pytest.raises(tt.TTBISError, match=r"--grid speed is given twice \(speed=1 and speed=2\)"):
        cli.parse_assignments(["speed=1", "speed=2"], "--grid")


# --------------------------------------------------------------------------- --out checked first
def _unwritable(tmp_path, kind):
    if kind == "missing directory":
        return tmp_path / "no" / "such" / "dir" / "out.csv", "does not exist"
    if kind == "a directory":
        return tmp_path, "is a directory"
    if kind == "parent is a file":
        (tmp_path / "file").write_text("x", encoding="utf-8")
        return tmp_path / "file" / "out.csv", "is not a directory"
    raise ValueError(kind)


@pytest.mark.parametrize("kind", ["missing directory", "a directory", "parent is a file"])
@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_unwritable_out_is_found_before_any_computation(
    capsys, tmp_path, no_computation, command, kind
):
    path, reason = _unwritable(tmp_path, kind)
    status, out, err = _main(capsys, command, "--case", "moving-force", "--out", str(path))
    assert status == 2 and len(err) == 1, err
    assert str(path) in err[0] and reason in err[0], err[0]


def test_out_without_permission_is_refused(tmp_path, monkeypatch):
    target = tmp_path / "out.csv"
    denied = {str(tmp_path), str(target)}
    real_access = os.access
    monkeypatch.setattr(
        cli.os, "access", lambda p, mode: str(p) not in denied and real_access(p, mode)
    )
    with pytest.raises(tt.TTBISError, match="no permission to create files in"):
        cli.check_output(target)
    target.write_text("", encoding="utf-8")
    with pytest.raises(tt.TTBISError, match=f"{target}: cannot write: no permission to write it"):
        cli.check_output(target)


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root writes anywhere")
def test_out_in_a_read_only_directory_is_refused(tmp_path, capsys, no_computation):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        status, _, err = _main(capsys, "run", "--out", str(folder / "run.csv"))
    finally:
        folder.chmod(0o700)
    assert status == 2 and "no permission" in err[0]


def test_writable_out_passes(tmp_path):
    cli.check_output(tmp_path / "new.csv")
    (tmp_path / "old.csv").write_text("x", encoding="utf-8")
    cli.check_output(tmp_path / "old.csv")
    cli.check_output(None)


# --------------------------------------------------------------------------- params subcommand
def _table_rows(stdout):
    """The printed table: header words and the first word (the name) of every row."""
    lines = stdout.splitlines()
    return lines[0].split(), [line.split()[0] for line in lines[1:]]


@pytest.mark.parametrize("case", sorted(CASES))
def test_params_lists_every_override_name(capsys, case):
    status, out, err = _main(capsys, "params", "--case", case)
    assert status == 0 and err == []
    header, names = _table_rows(out)
    assert header == ["name", "value", "unit", "range", "typical", "source", "doc"]
    assert names == tt.override_names(tt.load_case(case))


def test_params_shows_value_unit_range_typical_source_and_doc(capsys, tmp_path):
    out_csv = tmp_path / "params.csv"
    status, out, _ = _main(capsys, "params", "--case", "paper", "--out", str(out_csv))
    assert status == 0
    line = next(line for line in out.splitlines() if line.split()[0] == "speed")
    for text in ("83.3333", "m/s", "> 0", "0.01 to 250 m/s", "paper: 300 km/h", "train speed"):
        assert text in line, (text, line)
    with open(out_csv, newline="", encoding="utf-8") as fh:
        rows = {row["name"]: row for row in csv.DictReader(fh)}
    assert list(rows) == tt.override_names(tt.load_case("paper"))
    assert float(rows["speed"]["value"]) == 300 / 3.6  # full precision in the file
    assert rows["track.kp"]["source"].startswith("paper: rail pad stiffness")
    assert rows["with_track"]["value"] == "true" and rows["method"]["range"] == "rk4 | newmark"
    paper = tt.load_case("paper")  # the girders differ: both values, in full
    assert rows["bridge.EI"]["value"] == (
        f"right: {paper.bridge.right.EI!r}; left: {paper.bridge.left.EI!r}"
    )
    assert "sets bridge.right.EI, bridge.left.EI" in rows["bridge.EI"]["doc"]
    assert rows["modes"]["typical"] == "1 to 200" and rows["cars"]["range"] == "integer >= 1"
    assert rows["bridge.right.rayleigh_f1"]["source"] == "default"
    # sources are cut in the printed table, in full in the file
    dt_line = next(line for line in out.splitlines() if line.split()[0] == "dt")
    assert "reconstructed: our convergence study" in dt_line and "..." in dt_line
    assert rows["dt"]["source"].endswith("(about 9.6e-4 s) with this track")


def test_params_marks_overridden_values(capsys, tmp_path):
    out_csv = tmp_path / "p.csv"
    status, _, _ = _main(
        capsys, "params", "--case", "paper", "--set", "speed=50", "--out", str(out_csv)
    )
    assert status == 0
    with open(out_csv, newline="", encoding="utf-8") as fh:
        rows = {row["name"]: row for row in csv.DictReader(fh)}
    assert rows["speed"]["value"] == "50.0" and rows["speed"]["source"] == "override"


def test_help_of_run_points_to_params():
    proc = _cli("run --help")
    assert proc.returncode == 0 and "params --case" in proc.stdout


def test_unknown_name_gives_a_short_suggestion(capsys):
    status, _, err = _main(capsys, "run", "--set", "speeed=50")
    assert status == 2 and len(err) == 1
    assert "did you mean 'speed'" in err[0] and "params --case paper" in err[0]
    assert len(err[0]) < 200, len(err[0])  # it used to list all 100 names in 2,245 characters


@pytest.mark.parametrize("option", ["--grid", "--set"])
def test_sweep_unknown_name_gives_the_same_short_suggestion(capsys, no_computation, option):
    status, _, err = _main(capsys, "sweep", option, "speeed=1,2")
    assert status == 2 and len(err) == 1
    assert "did you mean 'speed'" in err[0] and len(err[0]) < 200, err[0]


# --------------------------------------------------------------------------- warnings
def test_warnings_print_as_one_clean_line(tmp_path):
    proc = _cli("modes --case moving-force --set speed=300", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert lines == [
        "warning: UnusualValueWarning: Scenario.speed = 300 m/s is outside the typical range "
        "0.01 to 250 m/s (train speed); it is used as given, check it"
    ]


def test_a_warning_before_an_error_joins_the_error_line(capsys):
    status, _, err = _main(
        capsys, "run", "--case", "moving-force", "--set", "speed=1e6", "--set", "dt=2"
    )
    assert status == 2 and len(err) == 1, err
    assert err[0].startswith("error: dt = 2 s is beyond the RK4 stability limit")
    assert "(after warning: UnusualValueWarning: Scenario.speed = 1e6 m/s" in err[0]


# --------------------------------------------------------------------------- case files by path
def test_case_file_by_relative_path_from_another_directory(tmp_path):
    project = tmp_path / "project"
    project.mkdir()
    (project / "short.toml").write_text(
        (DATA_DIR / "paper.toml").read_text(encoding="utf-8").replace('case = "paper"\n', ""),
        encoding="utf-8",
    )
    work = tmp_path / "work"
    work.mkdir()
    relative = os.path.join("..", "project", "short.toml")
    proc = _cli(f"modes --case {relative} --set bridge.length=40", cwd=work)
    assert proc.returncode == 0, proc.stderr
    proc = _cli(f"params --case {relative} --out p.csv", cwd=work)
    assert proc.returncode == 0, proc.stderr
    with open(work / "p.csv", newline="", encoding="utf-8") as fh:
        rows = {row["name"]: row for row in csv.DictReader(fh)}
    assert rows["car.body.mass"]["source"] == "published: Wu & Yang 2003"


def test_run_peaks_only_and_max_seconds(tmp_path):
    """``--peaks-only`` prints the peaks without a history; ``--max-seconds`` refuses early."""
    base = [sys.executable, "-m", "ttbis_core", "run", "--case", "paper", "--set", "duration=0.05"]
    ok = subprocess.run(base + ["--peaks-only"], capture_output=True, text=True, cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert "car0.bounce" in ok.stdout
    both = subprocess.run(
        base + ["--peaks-only", "--out", "x.csv"], capture_output=True, text=True, cwd=tmp_path
    )
    assert both.returncode == 2 and "--peaks-only" in both.stderr
    assert not (tmp_path / "x.csv").exists()
    slow = subprocess.run(
        base + ["--max-seconds", "1e-6"], capture_output=True, text=True, cwd=tmp_path
    )
    assert slow.returncode == 2
    assert len(slow.stderr.strip().splitlines()) == 1 and "budget" in slow.stderr


# --------------------------------------------------------------------------- sweep subcommand
def _store_rows(path):
    """The data rows of a sweep's store file, as dicts."""
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def test_sweep_subcommand_on_any_parser(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    cli.add_sweep_parser(parser.add_subparsers(dest="command"))
    out = tmp_path / "t.csv"
    args = parser.parse_args(
        ["sweep", "--case", "moving-force", "--grid", "speed=20,30", "--set", "duration=1.0"]
        + ["--workers", "1", "--outputs", "bridge.*", "--out", str(out), "--no-progress"]
    )
    assert cli.execute(args) == 0
    assert len(_store_rows(out)) == 2 and capsys.readouterr().err == ""
    args = parser.parse_args(["sweep", "--case", "moving-force", "--set", "nope=1"])
    assert cli.execute(args) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_sweep_on_dask_local_and_at_an_address(capsys, tmp_path):
    from dask.distributed import LocalCluster

    base = tt.load_case("moving-force", {"duration": 0.5})
    expected = tt.sweep(base, {"speed": [10, 20, 30]}, map=map, progress=False)
    argv = ["sweep", "--case", "moving-force", "--set", "duration=0.5"]
    argv += ["--grid", "speed=10:30:10", "--no-progress", "--out"]

    def check(address, out):
        status, _, err = _main(capsys, *argv, str(out), "--dask", address)
        # Dask's own notice when another program holds its usual HTTP port
        err = [line for line in err if "Port 8787 is already in use" not in line]
        assert status == 0 and err == [], err
        rows = _store_rows(out)
        assert [row["hash"] for row in rows] == expected["hash"].tolist()
        peaks = [float(row["peak.bridge.mid"]) for row in rows]
        assert peaks == expected["peak.bridge.mid"].tolist()

    check("local", tmp_path / "local.csv")
    cluster = LocalCluster(
        n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    )
    with cluster:
        check(cluster.scheduler_address, tmp_path / "address.csv")


def test_sweep_at_an_unreachable_dask_address_is_a_user_error(capsys, no_computation):
    status, _, err = _main(capsys, "sweep", "--dask", "no-port-here")
    assert status == 2 and len(err) == 1 and "no-port-here" in err[0], err


# --------------------------------------------------------------------------- exit status
def test_sweep_with_some_or_all_runs_failed(capsys):
    argv = ["sweep", "--case", "moving-force", "--set", "duration=0.2", "--workers", "1"]
    status, out, err = _main(capsys, *argv, "--grid", "speed=20,-5", "--no-progress")
    assert status == 0 and len(out.splitlines()) == 3
    assert err == ["warning: UserWarning: 1 of 2 runs failed (see the status column)"]
    status, _, err = _main(capsys, *argv, "--grid", "speed=-5,-6", "--no-progress")
    assert status == 1 and len(err) == 1, err
    assert err[0].startswith("error: every run failed; first: ") and "speed" in err[0]


@pytest.mark.parametrize(
    ("raised", "status", "line"),
    [
        (OSError(errno.ENOSPC, "No space left on device"), 1, "error: [Errno 28] No space"),
        (KeyboardInterrupt(), 130, "interrupted; finished runs are kept in the store"),
        (tt.TTBISError("bad\nvalue"), 2, "error: bad value"),
    ],
)
def test_one_exit_status_policy(capsys, monkeypatch, tmp_path, raised, status, line):
    def failing(*args, **kwargs):
        raise raised

    monkeypatch.setattr(importlib.import_module("ttbis_core.sweep"), "sweep", failing)
    argv = ["sweep", "--case", "moving-force", "--out", str(tmp_path / "s.csv")]
    got, _, err = _main(capsys, *argv)
    assert got == status and len(err) == 1 and err[0].startswith(line), err
    monkeypatch.setattr(importlib.import_module("ttbis_core.simulate"), "simulate", failing)
    got, _, err = _main(capsys, "run", "--case", "moving-force")
    assert got == status and len(err) == 1, err
    assert err[0].startswith("interrupted" if status == 130 else line), err


def test_a_malformed_command_line_is_one_line_with_status_2(capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["sweep", "--workers", "2", "--dask", "local"])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--dask" in err[0] and "sweep --help" in err[0], err


def test_help_lists_the_exit_statuses():
    text = cli.build_parser().format_help()
    assert "exit status, the same for every subcommand:" in text
    for code in ("0", "1", "2", "130"):
        assert f"\n  {code:<5}" in text, code
    assert "  2    a user error" in text and "  130  interrupted" in text
