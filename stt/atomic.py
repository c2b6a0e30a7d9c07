"""Atomic file writes: a reader (or an interrupted workflow) never sees a half-written file.

Each writer goes to a temporary file in the destination directory and is moved into
place with :func:`os.replace`, which is atomic on POSIX file systems.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator

__all__ = ["atomic_path", "atomic_write_text", "atomic_write_bytes", "write_csv", "write_json", "FLOAT_FORMAT"]


@contextlib.contextmanager
def atomic_path(path, *, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path``, on error it is removed."""
    dest = Path(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=suffix or dest.suffix or ".tmp", dir=dest.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o644)
        os.replace(tmp_path, dest)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def atomic_write_bytes(path, data: bytes) -> None:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def atomic_write_text(path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


#: The one float format of every CSV the project writes: equal numbers, equal bytes.
FLOAT_FORMAT = "%.9g"


def write_csv(table, path) -> None:
    """A pandas table as CSV: :data:`FLOAT_FORMAT`, ``\\n`` line ends, missing values as
    empty cells, no index; written atomically."""
    atomic_write_text(path, table.to_csv(index=False, float_format=FLOAT_FORMAT, na_rep="", lineterminator="\n"))


def write_json(path, doc, *, sort_keys: bool = True) -> None:
    """``doc`` as indented JSON (no NaN or Infinity: :func:`stt.jsonsafe.json_safe` first),
    one trailing newline; written atomically."""
    import json

    from .jsonsafe import json_safe

    atomic_write_text(path, json.dumps(json_safe(doc), indent=2, sort_keys=sort_keys, allow_nan=False) + "\n")
