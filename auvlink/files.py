"""Files: the user's text files read with one clear error, and files that must survive a crash
mid-write (temp file in the same folder, fsync, rename)."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path


def atomic_write_json(path: Path, doc: object) -> None:
    """Replace ``path`` with ``doc`` as JSON; a reader sees the old file or the new, never half."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(doc, f, indent=1, sort_keys=True)
            f.write("\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_user_text(path: Path, error: type[Exception] = ValueError) -> str:
    """A text file the user named (vehicle, scenario, metadata), as UTF-8; ``error`` with one
    line saying why it cannot be read (not text, no permission) instead of a traceback."""
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not a UTF-8 text file (byte {exc.start} cannot be read)") from None
    except OSError as exc:
        raise error(f"{path}: cannot read: {exc.strerror}") from None
