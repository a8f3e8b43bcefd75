"""`groundstation log summary|plot|export|compare|recover` as a user runs them: output,
files written and the one-line errors with status 2 (the reading itself, in process:
tests/unit/groundstation/test_logs.py)."""

from __future__ import annotations

import csv
import json
import shutil

import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from groundstation.logreview.export import csv_name
from groundstation.logreview.reader import read_log
from groundstation.logreview.synthetic import write_synthetic_log
from tests.support.logs import (
    DURATION,
    RATE,
    TOPICS,
    N,
    chunk_messages,
    cut_copy,
    record_bus_log,
    write_odd_types,
)
from tests.support.processes import run


def log_command(*args):
    return run("groundstation", "log", *args)


def test_summary_cli_text_and_json(synthetic_log):
    done = log_command("summary", synthetic_log)
    assert done.returncode == 0 and done.stderr == ""
    assert "auv/1/extra/unknown" in done.stdout and "mode AUTO -> SURFACE" in done.stdout
    done = log_command("summary", synthetic_log, "--json")
    data = json.loads(done.stdout)
    assert data["messages"] == TOPICS * N and data["finished"] is True
    assert {t["key"] for t in data["topics"]} >= {"auv/1/status", "auv/1/extra/unknown"}


@pytest.mark.parametrize(
    ("command", "content", "needle"),
    [
        ("summary", b"", "empty file"),
        ("summary", b"hello, not mcap", "not an MCAP file"),
        ("summary", None, "No such file"),
        ("plot", b"hello, not mcap", "not an MCAP file"),
        ("export", b"", "empty file"),
        ("recover", b"hello, not mcap", "not an MCAP file"),
        ("recover", None, "No such file"),
        ("recover", "directory", "Is a directory"),
        ("summary", "directory", "Is a directory"),
    ],
)
def test_unreadable_files_give_one_line_and_status_2(tmp_path, content, needle, command):
    path = tmp_path / "input.mcap"
    if content == "directory":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    extra = ["-o", tmp_path / "out"] if command == "plot" else []
    done = log_command(command, path, *extra)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and needle.lower() in lines[0].lower(), lines
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "command",
    [
        ("plot", "{log}", "-o", "/proc/no-such-dir/figures"),
        ("export", "{log}", "-o", "/proc/no-such-dir/csv"),
        ("compare", "{log}", "{log}", "-o", "/proc/no-such-dir/cmp"),
        ("recover", "{log}", "-o", "/proc/no-such-dir/out.mcap"),
    ],
)
def test_an_output_that_cannot_be_written_is_one_line_and_status_2(synthetic_log, command):
    done = log_command(*(a.format(log=synthetic_log) for a in command))
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot write /proc/no-such-dir" in lines[0], lines


def test_a_recording_cut_right_after_its_magic_recovers_to_an_empty_whole_file(tmp_path):
    cut = tmp_path / "cut.mcap"
    with open(cut, "wb") as f:
        Writer(f).start()
    cut.write_bytes(cut.read_bytes()[:8])
    done = log_command("recover", cut)
    assert done.returncode == 0, done.stderr
    assert "ends before its first record" in done.stdout
    with open(tmp_path / "cut.recovered.mcap", "rb") as f:
        reader = make_reader(f)
        assert reader.get_summary() is not None
        assert list(reader.iter_messages()) == []
    assert not list(tmp_path.glob("*.part"))


def test_export_writes_one_csv_per_topic(synthetic_log, tmp_path):
    out = tmp_path / "csv"
    done = log_command("export", synthetic_log, "-o", out)
    assert done.returncode == 0, done.stderr
    files = sorted(p.name for p in out.iterdir())
    assert len(files) == TOPICS and csv_name("auv/1/control/command") in files
    with open(out / csv_name("auv/1/nav/estimate")) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == N
    assert list(rows[0])[:3] == ["t", "log_time", "x"]
    assert sum(r["x"] == "" for r in rows) == int(RATE)  # the dropout: null -> empty cell
    with open(out / csv_name("auv/1/control/command")) as f:
        header = next(csv.reader(f))
    assert [h for h in header if h.startswith("thrust_")] == [f"thrust_{j}" for j in range(8)]
    default = tmp_path / "copy.mcap"
    shutil.copy(synthetic_log, default)
    assert log_command("export", default).returncode == 0
    assert (default.with_name("copy_csv") / csv_name("auv/1/status")).is_file()


def test_plot_writes_the_figures(synthetic_log, tmp_path):
    out = tmp_path / "figures"
    done = log_command("plot", synthetic_log, "-o", out)
    assert done.returncode == 0, done.stderr
    names = {p.name for p in out.iterdir()}
    assert names == {
        "path.png",
        "positions.png",
        "velocities.png",
        "errors.png",
        "disturbance.png",
        "forces.png",
        "thrusters.png",
    }
    for p in out.iterdir():
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000


def test_compare_side_by_side_and_overlaid(synthetic_log, tmp_path):
    other = tmp_path / "other.mcap"
    write_synthetic_log(other, 30.0, RATE, seed=1)
    done = log_command("compare", synthetic_log, other, "-o", tmp_path / "cmp")
    assert done.returncode == 0, done.stderr
    text = done.stdout
    assert f"A: {synthetic_log}" in text and f"B: {other}" in text
    line = next(ln for ln in text.splitlines() if ln.startswith("messages"))
    assert line.split()[1:] == [
        str(TOPICS * N),
        str(6 * int(30 * RATE)),
        str(6 * int(30 * RATE) - TOPICS * N),
    ]
    line = next(ln for ln in text.splitlines() if ln.startswith("duration"))
    assert [float(x) for x in line.split()[2:4]] == pytest.approx([DURATION - 0.01, 29.99])
    assert "tracking (setpoint - truth) x RMS" in text
    figures = {p.name for p in (tmp_path / "cmp").iterdir()}
    assert figures >= {"path.png", "positions.png", "velocities.png", "errors.png", "forces.png"}


def test_a_killed_file_is_summarised_with_one_warning_and_recovered(synthetic_log, tmp_path):
    cut = cut_copy(synthetic_log, tmp_path / "cut.mcap", 0.6)
    readable = sum(len(s) for s in read_log(cut).series.values())
    done = log_command("summary", cut)
    assert done.returncode == 0
    warnings = done.stderr.strip().splitlines()
    assert len(warnings) == 1 and "warning" in warnings[0] and "log recover" in warnings[0]
    assert "tracking (setpoint - truth)" in done.stdout

    whole = tmp_path / "whole.mcap"
    done = log_command("recover", cut, "-o", whole)
    assert done.returncode == 0, done.stderr
    with open(whole, "rb") as f:
        assert make_reader(f).get_summary().statistics.message_count == readable
    again = log_command("recover", cut, "-o", whole)
    assert again.returncode == 2 and "exists" in again.stderr


@pytest.mark.parametrize("command", ["summary", "plot", "compare"])
def test_values_of_the_wrong_type_are_reported_not_a_traceback(tmp_path, command):
    path = write_odd_types(tmp_path / "odd_types.mcap")
    extra = {"summary": [], "plot": ["-o", tmp_path / "figures"], "compare": [path]}[command]
    done = log_command(command, path, *extra)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr and "values of x" in done.stderr


@pytest.fixture(scope="module")
def damaged_logs(tmp_path_factory) -> list:
    """A small real recording (the recorder on a real bus) damaged four ways: cut in its
    header, in its third chunk and in its summary; one bit flipped in its second chunk."""
    folder = tmp_path_factory.mktemp("damaged")
    source = record_bus_log(folder / "whole.mcap")
    content = source.read_bytes()
    ends = [end for end, _ in chunk_messages(source)]
    flipped = bytearray(content)
    flipped[(ends[0] + ends[1]) // 2] ^= 0x10
    copies = {
        "cut-in-header": content[:20],
        "cut-in-chunk": content[: (ends[1] + ends[2]) // 2],
        "cut-in-summary": content[:-30],
        "flipped-chunk": bytes(flipped),
    }
    for name, data in copies.items():
        (folder / f"{name}.mcap").write_bytes(data)
    return [folder / f"{name}.mcap" for name in copies]


@pytest.mark.timeout(420)
@pytest.mark.parametrize("command", ["summary", "plot", "export", "recover"])
def test_damaged_recordings_give_a_result_or_one_error_line(damaged_logs, command, tmp_path):
    """The in-process fuzz over every cut and flip: tests/unit/groundstation/test_log_damage.py.
    Plot (tens of seconds a file on a busy machine) leaves out the cut in the summary: it reads
    every message, as the whole file that test_plot_writes_the_figures plots."""
    for path in damaged_logs:
        if command == "plot" and path.stem == "cut-in-summary":
            continue
        output = [] if command == "summary" else ["-o", tmp_path / f"{path.stem}.out"]
        done = run("groundstation", "log", command, path, *output, timeout=200)
        lines = done.stderr.splitlines()
        assert "Traceback" not in done.stderr, (path.name, done.stderr)
        if done.returncode == 2:
            assert len(lines) == 1 and lines[0].startswith("groundstation: error: "), lines
        else:
            assert done.returncode == 0, (path.name, done.stderr)
            assert all(w.startswith("groundstation: warning: ") for w in lines), lines
            if command in ("summary", "recover"):  # plot and export of no messages: no files
                assert done.stdout, (path.name, done.stderr)
