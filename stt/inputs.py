"""The files a user names: reading inputs and checking outputs, with the path in every message.

Every loader (config, tube, MCAP log) reads through :func:`read_bytes` / :func:`read_text`,
so what the operating system reports about a path -- missing, a directory, a symlink
loop, no permission, not UTF-8 -- reaches the user as one sentence naming the path
instead of a traceback. :func:`check_outputs` is the command line's guard against
writing over an input or onto a directory (docs/design.md section 7: bad input exits 2,
and nothing is written).
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path
from typing import Mapping

#: The longest file name (bytes) of the file systems we write to.
_NAME_MAX = 255

__all__ = ["InputError", "read_bytes", "read_text", "check_outputs", "check_output_path", "distinct_inputs", "same_file"]


class InputError(ValueError):
    """A path that cannot be used: the message starts with the path (or the option) named."""

    def __init__(self, path, reason: str):
        super().__init__(f"{path}: {reason}")
        self.path = str(path)
        self.reason = reason


def _os_reason(exc: OSError) -> str:
    if exc.errno == errno.ELOOP:
        return "symbolic link loop (the path cannot be resolved)"
    if exc.errno == errno.ENOENT:
        return "does not exist"
    if exc.errno == errno.EISDIR:
        return "is a directory, not a file"
    if exc.errno == errno.EACCES:
        return "permission denied"
    return exc.strerror or type(exc).__name__


def read_bytes(path, *, what: str = "file") -> bytes:
    """The contents of the regular file ``path``; :class:`InputError` naming it otherwise."""
    p = Path(path)
    try:
        st = os.stat(p)  # follows symlinks; a loop raises ELOOP here
    except OSError as exc:
        reason = _os_reason(exc)
        raise InputError(p, f"{what} does not exist" if reason == "does not exist" else f"{what}: {reason}") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(p, f"{what} is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(p, f"{what} is not a regular file")
    try:
        return p.read_bytes()
    except OSError as exc:
        raise InputError(p, f"{what}: {_os_reason(exc)}") from None


def read_text(path, *, what: str = "file") -> str:
    """:func:`read_bytes` decoded as UTF-8; binary content is refused with the byte offset."""
    data = read_bytes(path, what=what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(path, f"{what} is not UTF-8 text (undecodable byte at offset {exc.start})") from None


def same_file(a, b) -> bool:
    """``a`` and ``b`` name one file: the same inode when both exist, else the same real path."""
    try:
        return os.path.samefile(a, b)
    except OSError:  # one is missing, or a symlink loop
        return os.path.realpath(a) == os.path.realpath(b)


def check_output_path(path, option: str = "output") -> None:
    """Refuse an output that names a directory (an existing one, or a name ending in ``/``)
    or exists and is not a regular file (a device, a FIFO, a socket), which the atomic
    writer's rename would replace by a regular file."""
    text = os.fspath(path)
    if text.endswith(("/", os.sep)) and not os.path.isdir(text):
        raise InputError(text, f"{option} ends with a path separator (a directory name); give a file name")
    if os.path.isdir(text):
        raise InputError(text, f"{option} is a directory; give a file name")
    from .atomic import temporary_name

    if len(os.fsencode(temporary_name(Path(text)))) > _NAME_MAX:
        raise InputError(text, f"{option}: the file name is too long ({len(os.fsencode(Path(text).name))} bytes; "
                               "the writer's temporary file beside it must stay within 255)")
    try:
        st = os.stat(text)
    except OSError as exc:  # missing: to be created
        if exc.errno == errno.ELOOP:
            raise InputError(text, f"{option}: {_os_reason(exc)}") from None
        return
    if not stat.S_ISREG(st.st_mode):
        raise InputError(text, f"{option} exists and is not a regular file (a device, FIFO or socket); refusing to replace it")


def distinct_inputs(paths: Mapping[str, object]) -> None:
    """Refuse two names (labels, options) of one file: the same path, a symbolic or hard link."""
    items = [(k, v) for k, v in paths.items() if v is not None]
    for i, (a, p) in enumerate(items):
        for b, q in items[i + 1 :]:
            if same_file(p, q):
                raise InputError(q, f"the same file is given twice ({a}: {p} and {b}: {q})")


def check_outputs(outputs: Mapping[str, object], inputs: Mapping[str, object]) -> None:
    """Refuse, before anything is computed, an output that is a directory or not a regular
    file (:func:`check_output_path`), resolves to an input (``--out t.json --tube t.json``)
    or to another output. The command line and the API (:mod:`stt.api`) both call it.

    ``outputs`` and ``inputs`` map an option name (``--out``) to a path; ``None`` is skipped.
    """
    outs = {k: Path(v) for k, v in outputs.items() if v is not None}
    ins = {k: Path(v) for k, v in inputs.items() if v is not None}
    for opt, p in outs.items():
        check_output_path(outputs[opt], opt)
        for in_opt, q in ins.items():
            if same_file(p, q):
                raise InputError(p, f"{opt} is the same file as the input {q} ({in_opt}); refusing to overwrite an input")
    names = list(outs)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            if same_file(outs[a], outs[b]):
                raise InputError(outs[a], f"{a} and {b} name the same file")
