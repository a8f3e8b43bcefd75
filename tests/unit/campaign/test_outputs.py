"""The campaign folder: journal, resumption, the spec's hash, the tables."""

from __future__ import annotations

import csv
import importlib.util

import pytest

from campaign.outputs import CampaignDir, OutputError


def _result(run: str, status: str = "ok", path_rms: float = 0.1) -> dict:
    return {
        "run": run,
        "draw": int(run[1:6]),
        "point": 0,
        "controller": run.rsplit("-", 1)[1],
        "seed": 5,
        "status": status,
        "inputs": {"event1.current.speed": 0.2},
        "gains": [["all", "wc", 2.0]],
        "metrics": {"path_rms": path_rms, "recovery_path": None},
    }


def test_the_journal_keeps_the_last_line_of_a_run_and_cuts_a_torn_one(tmp_path):
    folder = CampaignDir(tmp_path / "c")
    folder.prepare("seed = 1\n", "aaa")
    with folder.open_journal() as j:
        j.append(_result("d00000-g000-ladrc", "failed"))
        j.append(_result("d00001-g000-ladrc"))
        j.append(_result("d00000-g000-ladrc"))
    with open(folder.journal, "ab") as f:
        f.write(b'{"run": "d00002-g000-ladrc", "sta')  # killed mid-line
    results = folder.results()
    assert set(results) == {"d00000-g000-ladrc", "d00001-g000-ladrc"}
    assert results["d00000-g000-ladrc"]["status"] == "ok"
    with folder.open_journal() as j:
        j.append(_result("d00002-g000-ladrc"))
    lines = folder.journal.read_text().splitlines()
    assert len(lines) == 4 and all(line.startswith("{") and line.endswith("}") for line in lines)
    assert "d00002-g000-ladrc" in folder.results()


def test_another_specs_results_are_refused_unless_forced(tmp_path):
    folder = CampaignDir(tmp_path / "c")
    folder.prepare("seed = 1\n", "aaa")
    with folder.open_journal() as j:
        j.append(_result("d00000-g000-ladrc"))
    before = folder.journal.read_bytes()
    with pytest.raises(OutputError, match="--force"):
        folder.check("bbb")
    assert folder.journal.read_bytes() == before
    folder.check("aaa")  # the same spec: resumes
    folder.check("bbb", force=True)
    folder.prepare("seed = 2\n", "bbb")
    assert not folder.journal.exists() and folder.spec.read_text() == "seed = 2\n"
    assert folder.digest.read_text().strip() == "bbb"


def test_the_table_has_a_row_per_run_with_inputs_gains_and_metrics(tmp_path):
    folder = CampaignDir(tmp_path / "c")
    folder.prepare("", "aaa")
    rows = [_result("d00000-g000-ladrc", path_rms=0.25), _result("d00000-g000-pid", "refused")]
    tables = folder.write_tables(rows)
    assert tables.written[0] == folder.csv
    table = list(csv.DictReader(folder.csv.open()))
    assert [r["run"] for r in table] == ["d00000-g000-ladrc", "d00000-g000-pid"]
    assert table[0]["in.event1.current.speed"] == "0.2"
    assert table[0]["gain.all.wc"] == "2.0"
    assert table[0]["path_rms"] == "0.25" and table[0]["recovery_path"] == ""


@pytest.mark.optional(reason="Parquet is written only where pyarrow is installed")
def test_the_table_as_parquet(tmp_path):
    if importlib.util.find_spec("pyarrow") is None:
        pytest.skip("pyarrow is not installed")
    import pyarrow.parquet as pq

    folder = CampaignDir(tmp_path / "c")
    folder.prepare("", "aaa")
    tables = folder.write_tables([_result("d00000-g000-ladrc", path_rms=0.25)])
    assert folder.parquet in tables.written and not tables.skipped
    table = pq.read_table(folder.parquet).to_pylist()
    assert table[0]["run"] == "d00000-g000-ladrc" and table[0]["path_rms"] == 0.25
