"""A campaign's folder, ``out/campaigns/NAME/``: what it holds and how it is kept consistent.

- ``spec.toml`` and ``spec.sha256``: the spec as given and the digest of everything the results
  depend on (``CampaignSpec.digest``). A folder whose digest differs belongs to another
  experiment: it is refused unless the caller forces a fresh start.
- ``journal.jsonl``: one JSON line per finished run, appended and flushed as each lands, so a
  kill loses only the runs in flight. The last line of a run wins; a torn last line (a kill
  mid-write) is cut off when the journal is opened again.
- ``runs.csv`` and ``runs.parquet``: the journal as a table, rewritten whole at the end of every
  ``campaign run``; without pyarrow (the ``[campaign]`` extra) the Parquet one is skipped, and
  ``campaign run`` says so.
- ``scenarios/NAME-dNNNNN.toml``: each draw's scenario, as ``sitl --scenario`` reads it.
- ``stack/RUN.mcap``: the runs re-flown through the processes; ``report/``: figures, summary.
"""

from __future__ import annotations

import csv
import io
import os
import shutil
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import orjson

from auvlink.extras import install_hint
from campaign.metrics import METRIC_NAMES

DEFAULT_ROOT = Path("out/campaigns")
RESULT_COLUMNS = (
    "run",
    "draw",
    "point",
    "controller",
    "seed",
    "status",
    "reason",
    "digest",
    "worker",
    "form",
    "wall_s",
    "cpu_s",
)


class OutputError(RuntimeError):
    """A campaign folder that cannot be used as asked (another spec's results, unwritable)."""


class CampaignDir:
    """The folder of one campaign."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.spec = path / "spec.toml"
        self.digest = path / "spec.sha256"
        self.journal = path / "journal.jsonl"
        self.csv = path / "runs.csv"
        self.parquet = path / "runs.parquet"
        self.scenarios = path / "scenarios"
        self.stack = path / "stack"
        self.report = path / "report"

    def check(self, digest: str, force: bool = False) -> None:
        """Refuse a folder that holds another spec's results (nothing is changed); with
        ``force`` those results are the ones to be discarded by ``prepare``."""
        if not self.digest.is_file():
            if self.journal.exists():
                raise OutputError(f"{self.path} has a journal but no spec.sha256: not a campaign")
            return
        old = self.digest.read_text().strip()
        if old != digest and not force:
            raise OutputError(
                f"{self.path} holds results of another spec (sha256 {old[:16]}, this one "
                f"{digest[:16]}): rerun with --force to discard them, or give another name"
            )

    def prepare(self, text: str, digest: str) -> None:
        """Create the folder and write the spec; discard another spec's results first."""
        if self.digest.is_file() and self.digest.read_text().strip() != digest:
            for f in (self.journal, self.csv, self.parquet):
                f.unlink(missing_ok=True)
            for d in (self.scenarios, self.stack, self.report):
                shutil.rmtree(d, ignore_errors=True)
        self.scenarios.mkdir(parents=True, exist_ok=True)
        _write_atomic(self.spec, text)
        _write_atomic(self.digest, digest + "\n")

    def results(self) -> dict[str, dict]:
        """The journal's runs by id (the last line of each wins; a torn line is skipped)."""
        out: dict[str, dict] = {}
        if not self.journal.is_file():
            return out
        for line in self.journal.read_bytes().splitlines():
            try:
                doc = orjson.loads(line)
            except orjson.JSONDecodeError:
                continue
            if isinstance(doc, dict) and isinstance(doc.get("run"), str):
                out[doc["run"]] = doc
        return out

    def open_journal(self) -> Journal:
        return Journal(self.journal)

    def write_scenario(self, name: str, text: str) -> Path:
        path = self.scenarios / f"{name}.toml"
        if not path.is_file():
            _write_atomic(path, text)
        return path

    def write_tables(self, results: Iterable[dict]) -> Tables:
        """runs.csv, and runs.parquet where pyarrow is installed (else a line that says why
        not): what was written and what was skipped."""
        rows = [flatten(r) for r in results]
        columns = table_columns(rows)
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if row.get(k) is None else row.get(k) for k in columns})
        _write_atomic(self.csv, buffer.getvalue())
        tables = Tables([self.csv])
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            tables.skipped.append(
                f"parquet skipped: pyarrow is not installed ({install_hint('campaign')})"
            )
            return tables
        table = pa.Table.from_pylist([{k: row.get(k) for k in columns} for row in rows])
        tmp = self.parquet.with_name(self.parquet.name + ".tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, self.parquet)
        tables.written.append(self.parquet)
        return tables


@dataclass
class Tables:
    """The tables a campaign wrote, and a line for each optional one it could not."""

    written: list[Path]
    skipped: list[str] = field(default_factory=list)


class Journal:
    """The journal opened for appending: a torn last line is cut off first."""

    def __init__(self, path: Path) -> None:
        if path.is_file():
            data = path.read_bytes()
            if data and not data.endswith(b"\n"):
                with open(path, "r+b") as f:
                    f.truncate(data.rfind(b"\n") + 1)
        self._f = open(path, "ab")  # noqa: SIM115 - closed in close()

    def append(self, result: dict) -> None:
        """One line, flushed to the OS at once: a kill of this process loses nothing written."""
        self._f.write(orjson.dumps(result, option=orjson.OPT_APPEND_NEWLINE))
        self._f.flush()

    def close(self) -> None:
        self._f.close()

    def __enter__(self) -> Journal:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def flatten(result: dict) -> dict:
    """A journal line as one table row: inputs as ``in.NAME``, gains as ``gain.AXIS.KEY``."""
    row = {k: result.get(k) for k in RESULT_COLUMNS}
    for name, value in (result.get("inputs") or {}).items():
        row[f"in.{name}"] = value
    for axis, key, value in result.get("gains") or ():
        row[f"gain.{axis}.{key}"] = value
    metrics = result.get("metrics") or {}
    for name in METRIC_NAMES:
        row[name] = metrics.get(name)
    return row


def table_columns(rows: list[dict]) -> list[str]:
    """Result columns, then inputs and gains (in the order first seen), then the metrics."""
    extra: dict[str, None] = {}
    for row in rows:
        for k in row:
            if k.startswith(("in.", "gain.")):
                extra.setdefault(k)
    return [*RESULT_COLUMNS, *extra, *METRIC_NAMES]


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
