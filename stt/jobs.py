"""Workflow job helpers: a job's output and errors go to its log file."""

from __future__ import annotations

from pathlib import Path

__all__ = ["logged"]


class logged:
    """Send a job's stdout and stderr (and any traceback) to its log file.

    ``with logged(snakemake.log[0]): ...`` in a workflow script.
    """

    def __init__(self, path):
        self.path = Path(path)

    def __enter__(self):
        import sys

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w")
        self._saved = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = self._file
        return self

    def __exit__(self, exc_type, exc, tb):
        import sys
        import traceback

        if exc is not None:
            if isinstance(exc, ValueError | RuntimeError):
                print(f"error: {exc}", file=self._file)
            else:
                traceback.print_exception(exc_type, exc, tb, file=self._file)
        sys.stdout, sys.stderr = self._saved
        self._file.close()
        return False
