"""Running the workflow as a user would: snakemake in a subprocess, in a temporary copy."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
COPIED = ["Snakefile", "config", "workflow", "profiles", "reference"]


def copy_repo(dest: Path) -> Path:
    """The workflow's files under ``dest``; the package itself is the installed one."""
    for name in COPIED:
        src = REPO / name
        if src.is_dir():
            # symlinks=False: the schema link into the package becomes a plain file.
            shutil.copytree(src, dest / name, symlinks=False)
        else:
            shutil.copy2(src, dest / name)
    return dest


def snakemake(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(SNAKEMAKE), *args], cwd=workdir, capture_output=True, text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}")
    return proc
