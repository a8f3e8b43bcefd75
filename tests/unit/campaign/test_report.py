"""The report: its figures and summary from a journal, and the statistics it states."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from campaign.outputs import CampaignDir
from campaign.report import ReportError, failed, make_report


def _journal(folder: CampaignDir, draws: int = 40) -> None:
    rng = np.random.default_rng(0)
    folder.prepare("", "aaa")
    with folder.open_journal() as j:
        for d in range(draws):
            speed = float(rng.uniform(0, 0.3))
            for point, (wc, w0) in enumerate([(1.0, 5.0), (1.0, 10.0), (2.0, 5.0), (2.0, 10.0)]):
                for c, k in (("ladrc", 1.0), ("pid", 1.5)):
                    status = "refused" if (c == "pid" and d % 10 == 0) else "ok"
                    j.append(
                        {
                            "run": f"d{d:05d}-g{point:03d}-{c}",
                            "draw": d,
                            "point": point,
                            "controller": c,
                            "status": status,
                            "cpu_s": 0.1,
                            "inputs": {"event1.current.speed": speed, "event2.noise": 0.01},
                            "gains": [["all", "wc", wc], ["all", "w0", w0]],
                            "metrics": {
                                "path_rms": k * (0.01 + speed) / wc,
                                "path_max": 2 * k * speed,
                                "event_t": 10.0,
                                "recovery_path": None if d == 3 else 5.0 * k,
                                "saturated_s": 0.0,
                            },
                        }
                    )


@pytest.fixture(scope="module")
def report_of_160_runs(tmp_path_factory) -> tuple[CampaignDir, list]:
    """The report of the default journal (160 runs of each controller), made once: the tests
    that read it only read it, and making its seven figures is most of their time."""
    folder = CampaignDir(tmp_path_factory.mktemp("report") / "c")
    _journal(folder)
    return folder, make_report(folder)


def test_a_report_of_figures_and_a_summary(report_of_160_runs):
    folder, files = report_of_160_runs
    names = {f.name for f in files}
    assert names == {"cdf.png", "paired.png", "sensitivity.png", "gains_p95.png",
                     "failures.png", "convergence.png", "summary.md"}  # fmt: skip
    for f in files:
        assert f.stat().st_size > 1000
        assert f.parent == folder.report
    text = (folder.report / "summary.md").read_text()
    assert "LADRC is better on 144 of 144 paired draws" in text  # PID's 1.5x on every draw
    # the metric grows with the current and falls with wc; the noise plays no part
    assert "- ladrc: event1.current.speed +0.84, gain.all.wc -0.48, event2.noise +0.00" in text
    assert "- ladrc: lowest p95" in text and "at wc = 2, w0 = 5" in text
    assert "- ladrc: 4 of 160 (2.5%" in text  # draw 3 never recovered, at 4 gain points
    assert "- pid: 20 of 160 (12.5%" in text and "refused gains 16" in text
    assert "![cdf](cdf.png)" in text
    # the paired figure states the share where LADRC wins, of how many, with its interval
    said = Image.open(folder.report / "paired.png").info["Description"]
    assert said == (
        "LADRC is better on 144 of 144 paired draws (100.0%, Wilson 95 % interval 97.4%-100.0%)"
    )


def test_no_report_of_an_empty_journal(tmp_path):
    folder = CampaignDir(tmp_path / "c")
    folder.prepare("", "aaa")
    with pytest.raises(ReportError, match="no run"):
        make_report(folder)


def test_failures():
    assert failed({"status": "refused"})
    assert failed({"status": "ok", "metrics": {"event_t": 3.0, "recovery_path": None}})
    assert not failed({"status": "ok", "metrics": {"event_t": 3.0, "recovery_path": 2.0}})
    assert failed({"status": "ok", "metrics": {"event_t": None, "settle_path": None}})


def test_the_p95_interval_states_its_coverage_and_is_not_given_of_too_few_runs(
    tmp_path, report_of_160_runs
):
    big, _ = report_of_160_runs
    text = (big.report / "summary.md").read_text()
    assert "- ladrc: p95" in text and "over 160 runs, interval" in text
    assert "of coverage 95." in text and "of 160)" in text
    small = CampaignDir(tmp_path / "small")
    _journal(small, draws=6)  # 24 runs of LADRC: no 95 % interval of a p95 yet
    make_report(small)
    text = (small.report / "summary.md").read_text()
    line = next(x for x in text.splitlines() if x.startswith("- ladrc: p95"))
    assert "over 24 runs; too few runs (n < 59) for a 95 % interval of the p95" in line
    assert "one-sided: the p95 is at least" in line and "coverage 97.0%" in line
    # 4 of LADRC's 24 runs never recover: their p95 is "never", not a blank
    row = next(x for x in text.splitlines() if x.startswith("| ladrc |"))
    assert row.split(" | ")[6] == "never"
