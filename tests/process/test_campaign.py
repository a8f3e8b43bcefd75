"""`campaign run` and `campaign report` as a user runs them: a real Dask LocalCluster of two
worker processes, resumption (after a finished campaign, after SIGINT), refusals that change
nothing, and `--stack` re-flying a run through the real processes into an MCAP."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import psutil
from mcap.reader import make_reader

from campaign import cli
from campaign.execute import plan
from campaign.runs import fly_case
from campaign.spec import load_spec
from sitl.scenario import load_scenario
from tests.support.bus import free_endpoint, wait_for
from tests.support.processes import listening_addresses

CAMPAIGN = Path(sys.executable).with_name("campaign")

PAIRED = """\
name = "{name}"
seed = 21
draws = {draws}
sampling = "lhs"
duration = {duration}

[initial]
dy = {{ uniform = [-0.5, 0.5] }}

[[event]]
at = 2.0
type = "current"
speed = {{ uniform = [0.0, 0.3] }}
towards_deg = {{ uniform = [0.0, 360.0] }}

[gains.all]
wc = {wc}
"""


def _spec(tmp: Path, name: str = "pairs", draws: int = 3, duration: float = 6.0, wc="[2.0, 400.0]"):
    path = tmp / f"{name}.toml"
    path.write_text(PAIRED.format(name=name, draws=draws, duration=duration, wc=wc))
    return path


def campaign(*args: str, cwd: Path, timeout: float = 200) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(CAMPAIGN), *args], cwd=cwd, capture_output=True, text=True, timeout=timeout
    )


def _journal(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / "journal.jsonl").read_text().splitlines()]


def test_a_campaign_on_a_local_cluster_resumes_and_refuses_a_changed_spec(tmp_path):
    spec_file = _spec(tmp_path)
    done = campaign("run", str(spec_file), "--workers", "2", "--no-progress", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "local cluster of 2 worker processes" in done.stderr
    assert "12 runs flown (ok 6, refused 6), 0 already done, of 12" in done.stdout
    assert "2 workers checked" in done.stdout
    folder = tmp_path / "out" / "campaigns" / "pairs"
    journal = _journal(folder)
    assert len({r["run"] for r in journal}) == len(journal) == 12

    # the same digests serially, in this process
    spec = load_spec(spec_file)
    _, cases = plan(spec)
    serial = {c.run: fly_case(c) for c in cases}
    for r in journal:
        assert r["status"] == serial[r["run"]]["status"]
        assert r.get("digest") == serial[r["run"]].get("digest"), r["run"]
        assert r["reference"] == serial[r["run"]]["reference"]

    # each draw's scenario file is one sitl flies
    files = sorted((folder / "scenarios").glob("*.toml"))
    assert [f.name for f in files] == [f"pairs-d{d:05d}.toml" for d in range(3)]
    for f in files:
        assert len(load_scenario(f).events) == 2
    rows = (folder / "runs.csv").read_text().splitlines()
    assert len(rows) == 13 and rows[0].startswith("run,draw,point,controller,seed,status")
    assert (folder / "spec.sha256").read_text().strip() == spec.digest

    # rerun: nothing to fly
    before = (folder / "journal.jsonl").read_bytes()
    again = campaign("run", str(spec_file), "--workers", "2", "--no-progress", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "0 runs flown (none), 12 already done, of 12" in again.stdout
    assert "0 workers checked" in again.stdout  # no cluster started for nothing
    assert (folder / "journal.jsonl").read_bytes() == before

    # a changed spec: refused in one line, nothing touched; --force starts afresh
    spec_file.write_text(spec_file.read_text().replace("seed = 21", "seed = 22"))
    refused = campaign("run", str(spec_file), "--no-progress", cwd=tmp_path)
    assert refused.returncode == 2
    assert refused.stderr.strip().splitlines()[-1].startswith("campaign: error: ")
    assert "--force" in refused.stderr
    assert (folder / "journal.jsonl").read_bytes() == before
    forced = campaign("run", str(spec_file), "--serial", "--force", "--no-progress", cwd=tmp_path)
    assert forced.returncode == 0, forced.stderr
    assert "12 runs flown" in forced.stdout
    assert {r["seed"] for r in _journal(folder)} != {r["seed"] for r in journal}

    report = campaign("report", "pairs", cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    pngs = sorted(Path(line).name for line in report.stdout.split() if line.endswith(".png"))
    assert pngs == ["cdf.png", "convergence.png", "failures.png", "gains_p95.png", "paired.png",
                    "sensitivity.png"]  # fmt: skip
    summary = (folder / "report" / "summary.md").read_text()
    assert "refused gains 3" in summary  # wc = 400 rad/s at 100 Hz, for each draw


def test_sigint_stops_a_campaign_that_the_next_run_resumes(tmp_path):
    spec_file = _spec(tmp_path, "long", draws=20, duration=20.0, wc="2.0")
    folder = tmp_path / "out" / "campaigns" / "long"
    proc = subprocess.Popen(
        [str(CAMPAIGN), "run", str(spec_file), "--workers", "2", "--no-progress"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    journal = folder / "journal.jsonl"
    assert wait_for(lambda: journal.is_file() and len(journal.read_bytes().splitlines()) >= 6, 120)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert len(children) >= 2  # the worker processes
    pids = {proc.pid} | {c.pid for c in children}
    assert listening_addresses(pids) == {"127.0.0.1"}  # scheduler, workers, HTTP servers
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted by SIGINT" in err
    assert wait_for(lambda: not any(c.is_running() for c in children), 20)
    first = _journal(folder)
    assert 6 <= len(first) < 40, "the campaign ended before the signal: nothing to resume"
    assert len((folder / "runs.csv").read_text().splitlines()) == len(first) + 1

    resumed = campaign("run", str(spec_file), "--workers", "2", "--no-progress", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{40 - len(first)} runs flown (ok {40 - len(first)}), {len(first)} already done" in (
        resumed.stdout
    )
    final = _journal(folder)
    assert len({r["run"] for r in final}) == len(final) == 40
    assert final[: len(first)] == first  # the journal was only appended to
    _, cases = plan(load_spec(spec_file))
    by_run = {r["run"]: r for r in final}
    for case in (cases[0], cases[-1]):  # one from before the signal, one from after
        assert fly_case(case)["digest"] == by_run[case.run]["digest"]


def test_bad_command_lines_are_one_line_and_change_nothing(tmp_path, capsys, monkeypatch):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        'draws = 2\n\n[[event]]\nat = 1.0\ntype = "nav-noise"\nx = { uniform = [-1, 1] }\n'
    )
    out = tmp_path / "out"
    monkeypatch.chdir(tmp_path)
    cases = [
        (["run", str(bad)], "bad.toml:6: event 1 (nav-noise), field x: must be at least 0"),
        (["run", "no-such-campaign"], "no campaign spec 'no-such-campaign'"),
        (["run", "paper-robustness-mc", "--scheduler", "localhost"], "--scheduler must look like"),
        (["run", "paper-robustness-mc", "--workers", "0"], "--workers must be 1 or more"),
        (["run", "paper-robustness-mc", "--serial", "--workers", "2"], "--serial flies"),
        (["run", "paper-robustness-mc", "--limit", "0"], "--limit must be 1 or more"),
        (["report", "nothing"], "no campaign at"),
        (["run", "paper-robustness-mc", "--stack-by", "colour"], "invalid choice: 'colour'"),
    ]
    for args, words in cases:  # in this process: the command's main, as the script calls it
        try:
            status = cli.main([*args, "--out", str(out)])
        except SystemExit as exc:  # argparse's own errors
            status = exc.code
        err = capsys.readouterr().err
        assert status == 2, (args, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert lines[0].startswith(("campaign: error: ", "campaign run: error: ")), err
        assert words in lines[0]
        assert not out.exists()

    # as a process: the exit status and the one line, with a scheduler nobody answers for
    nobody = free_endpoint().replace("tcp/", "tcp://")
    done = campaign("run", str(_spec(tmp_path)), "--scheduler", nobody, "--out", str(out),
                    cwd=tmp_path)  # fmt: skip
    assert done.returncode == 2
    assert (
        done.stderr.strip().splitlines()[-1].startswith(f"campaign: error: cannot reach {nobody}")
    )
    assert not out.exists()


def test_stack_reflies_the_worst_run_through_the_processes_into_an_mcap(tmp_path):
    spec_file = tmp_path / "worst.toml"
    spec_file.write_text(
        'seed = 2\ndraws = 2\ncontrollers = ["pid"]\nduration = 20.0\n\n'
        '[[event]]\nat = 8.0\ntype = "displacement"\ndz = { uniform = [0.5, 3.0] }\n\n'
        "[gains.all]\nwc = 2.5\n"
    )
    done = campaign("run", str(spec_file), "--serial", "--stack", "1", "--no-progress",
                    cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    folder = tmp_path / "out" / "campaigns" / "worst"
    journal = _journal(folder)
    worst = max(journal, key=lambda r: r["metrics"]["path_rms"])
    assert f"--stack {worst['run']} (path_rms" in done.stdout and "completed" in done.stdout
    log = folder / "stack" / worst["run"] / "flight.mcap"
    with open(log, "rb") as f:
        reader = make_reader(f)
        topics = {channel.topic for _, channel, _ in reader.iter_messages()}
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert any(t.endswith("/sim/truth") for t in topics)
    assert any(t.endswith("/control/setpoint") for t in topics)
    assert metadata["scenario"]["name"] == f"worst-d{worst['draw']:05d}"
    assert metadata["simulator"]["seed"] == str(worst["seed"])
    assert metadata["autopilot"]["controller"] == "pid"
    params = (folder / "stack" / worst["run"] / "groundstation.log").read_text()
    assert "ADRC_X_WC" in params and "2.5" in params  # the run's gains, set as parameters


def test_without_pyarrow_the_parquet_table_is_skipped_with_a_line_that_says_so(tmp_path):
    """The command as a user runs it where pyarrow is not installed (None in sys.modules
    makes every import of it fail): the CSV table, and one line for the Parquet one."""
    spec_file = _spec(tmp_path, "no-parquet", draws=1, duration=2.0, wc="2.0")
    without_pyarrow = (
        "import sys; sys.modules['pyarrow'] = None; from campaign.cli import main; "
        "sys.exit(main(sys.argv[1:]))"
    )
    done = subprocess.run(
        [sys.executable, "-c", without_pyarrow, "run", str(spec_file), "--serial",
         "--no-progress"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "2 runs flown" in done.stdout and "1 worker checked" in done.stdout
    said = (
        "campaign: parquet skipped: pyarrow is not installed "
        "(pip install 'auv-ladrc-sitl[campaign]')"
    )
    assert said in done.stderr.splitlines()
    folder = tmp_path / "out" / "campaigns" / "no-parquet"
    assert len((folder / "runs.csv").read_text().splitlines()) == 3  # header, LADRC, PID
    assert not (folder / "runs.parquet").exists()
