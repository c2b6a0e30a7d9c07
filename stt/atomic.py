"""Atomic file writes: a reader (or an interrupted workflow) never sees a half-written file.

Each writer goes to a temporary file in the destination directory and is moved into
place with :func:`os.replace`, which is atomic on POSIX file systems.
"""

from __future__ import annotations

import contextlib
import glob
import os
import socket
import tempfile
from pathlib import Path
from typing import Iterator

__all__ = ["atomic_path", "temporary_name", "atomic_write_text", "atomic_write_bytes", "remove_stale_temporaries", "write_csv", "write_json",
           "csv_text", "stacked_csv", "FLOAT_FORMAT"]


def _owner_tag() -> str:
    return f"{socket.gethostname()}-{os.getpid()}"


def temporary_name(dest: Path, *, suffix: str | None = None) -> str:
    """The longest name the temporary of ``dest`` can have (its random part as ``X``)."""
    return f".{dest.name}.{_owner_tag()}.{'X' * 8}{suffix or dest.suffix or '.tmp'}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_temporaries(dest: Path) -> None:
    """Remove temporaries of ``dest`` left by a writer on this host that was killed
    (SIGKILL leaves no chance to clean up); a live writer's temporary is kept."""
    host = socket.gethostname()
    for p in dest.parent.glob(f".{glob.escape(dest.name)}.*"):
        owner = p.name[len(dest.name) + 2 :].split(".", 1)[0]
        h, _, pid = owner.rpartition("-")
        if h == host and pid.isdigit() and not _alive(int(pid)):
            with contextlib.suppress(FileNotFoundError):
                p.unlink()


@contextlib.contextmanager
def atomic_path(path, *, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path``, on error it is removed.

    The temporary is named after its writer (host and process id), so that the next write
    of ``path`` removes what a killed writer left behind. A ``path`` that is a directory or
    exists and is not a regular file (a device, a FIFO) is refused, never replaced.
    """
    from .inputs import check_output_path

    check_output_path(path)
    dest = Path(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(dest)
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.{_owner_tag()}.", suffix=suffix or dest.suffix or ".tmp", dir=dest.parent)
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


def csv_text(table) -> str:
    """A pandas table as CSV text: :data:`FLOAT_FORMAT`, ``\\n`` line ends, missing values
    as empty cells, no index."""
    return table.to_csv(index=False, float_format=FLOAT_FORMAT, na_rep="", lineterminator="\n")


def write_csv(table, path) -> None:
    """:func:`csv_text` of a pandas table, written atomically."""
    atomic_write_text(path, csv_text(table))


def stacked_csv(sources):
    """The CSV files ``sources`` stacked in the given order: ``(table, csv text)``.

    Cells are copied as text (nothing is parsed as a number), so the text is
    byte-identical whenever the sources are; every cell of the table is a ``str``.
    """
    import pandas as pd

    table = pd.concat([pd.read_csv(p, dtype=str, keep_default_na=False) for p in sources], ignore_index=True)
    return table, table.to_csv(index=False, lineterminator="\n")


def write_json(path, doc, *, sort_keys: bool = True) -> None:
    """``doc`` as indented JSON (no NaN or Infinity: :func:`stt.jsonsafe.json_safe` first),
    one trailing newline; written atomically."""
    import json

    from .jsonsafe import json_safe

    atomic_write_text(path, json.dumps(json_safe(doc), indent=2, sort_keys=sort_keys, allow_nan=False) + "\n")
