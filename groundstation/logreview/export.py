"""CSV per topic: one row per message, columns t, log_time and the record's fields.

Arrays of numbers (the thruster commands) become numbered columns (thrust_0, thrust_1, ...),
lists of names (the failed thrusters) one comma-separated cell, nested objects (the foxglove
pose) JSON text; integers and booleans of the known topics are written as such (19, true);
null and missing values are empty cells.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from groundstation.logreview.columns import schema_kinds
from groundstation.logreview.reader import LogData, Series


def csv_name(key: str) -> str:
    """``auv/1/sim/truth`` -> ``auv_1_sim_truth.csv``."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in key) + ".csv"


def _columns(s: Series) -> tuple[list[str], list[list]]:
    """Header and cell values: integers and booleans of a known topic's schema as such (the
    reader holds every number as a float)."""
    kinds = schema_kinds(s.key)
    names, cols = ["t", "log_time"], [s.t.tolist(), s.log_time.tolist()]
    for name, values in s.columns.items():
        if values.ndim == 2:
            for j in range(values.shape[1]):
                names.append(f"{name}_{j}")
                cols.append(values[:, j].tolist())
            continue
        names.append(name)
        kind = kinds.get(name, set())
        if values.dtype != object and ("integer" in kind or "boolean" in kind):
            as_type = _boolean if "boolean" in kind else int
            cols.append([as_type(v) if math.isfinite(v) else None for v in values.tolist()])
        else:
            cols.append(values.tolist())
    return names, cols


def _boolean(value: float) -> str:
    return "true" if value > 0.5 else "false"


def _cell(value: object) -> object:
    if isinstance(value, float):
        if not math.isfinite(value):
            return ""
        return repr(value)
    if value is None:
        return ""
    if isinstance(value, dict | list):
        return json.dumps(value)
    return value


def export_series(s: Series, path: Path) -> int:
    """Write one topic; returns the row count."""
    names, cols = _columns(s)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for row in zip(*cols, strict=True):
            w.writerow([_cell(v) for v in row])
    return len(s)


def export_log(log: LogData, directory: Path) -> dict[str, Path]:
    """One CSV per topic into ``directory`` (created); returns key -> file."""
    directory.mkdir(parents=True, exist_ok=True)
    written = {}
    for key, s in log.series.items():
        path = directory / csv_name(key)
        export_series(s, path)
        written[key] = path
    return written
