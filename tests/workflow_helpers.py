"""Running the workflow as a user would: snakemake in a subprocess, in a temporary copy."""

from __future__ import annotations

import fcntl
import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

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


def snakemake(workdir: Path, *args: str, check: bool = True, env: dict | None = None) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(SNAKEMAKE), *args], cwd=workdir, capture_output=True, text=True, env=env)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}")
    return proc


#: The `cluster` extra (pyproject.toml), kept out of the venv so that local runs do not
#: load it: installed once, at the pinned versions, into this directory.
CLUSTER_EXTRA_DIR = Path(sys.prefix) / "cluster-extra"
CLUSTER_PACKAGES = ["snakemake-executor-plugin-slurm", "snakemake-executor-plugin-slurm-jobstep"]


def cluster_extra_env() -> dict:
    """Environment in which snakemake finds the SLURM executor (``make cluster`` installs it
    into the venv instead); skips, saying why, when it can be neither found nor installed.
    The plugins' own dependencies (numpy, pandas, the snakemake interfaces) are the venv's."""
    env = dict(os.environ)
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is not None:
        return env
    marker = CLUSTER_EXTRA_DIR / ".installed"
    CLUSTER_EXTRA_DIR.parent.mkdir(parents=True, exist_ok=True)
    # Test processes run in parallel (pytest -n): one installs, the others wait for it.
    with open(CLUSTER_EXTRA_DIR.parent / ".cluster-extra.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not marker.is_file():
            cmd = [sys.executable, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-deps",
                   "--target", str(CLUSTER_EXTRA_DIR), "-c", str(REPO / "constraints.txt"), *CLUSTER_PACKAGES]
            proc = subprocess.run(cmd, capture_output=True, text=True)
            if proc.returncode != 0:
                pytest.skip(f"cannot install the cluster extra ({' '.join(CLUSTER_PACKAGES)}): {proc.stderr[-500:]}")
            marker.write_text(" ".join(CLUSTER_PACKAGES) + "\n")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(CLUSTER_EXTRA_DIR), env.get("PYTHONPATH")]))
    return env


#: A sweep of three ``u_max`` values (one infeasible for the proposed method) with its frontier:
#: the sweep tests' run and the cluster test's, written to ``config/sweeps/tiny.yaml``.
TINY_SWEEP = {"sweep": {"name": "tiny", "parameters": {"controller.u_max": [0.15, 0.8, 1.2]},
                        "methods": ["proposed", "das"], "batch_size": 2,
                        "frontier": {"parameter": "controller.u_max", "tol": 1.0e-3}}}
TINY_SWEEP_FILES = {"config/sweeps/tiny.yaml": TINY_SWEEP}
TINY_SWEEP_ARGS = ("--configfile", "config/sweeps/tiny.yaml")


def write_files(work: Path, files: dict | None) -> Path:
    """``files`` (relative path -> a document, written as YAML) in the copy ``work``."""
    import yaml

    for rel, doc in (files or {}).items():
        (work / rel).write_text(yaml.safe_dump(doc))
    return work


def shared_run(tmp_path_factory, name: str, *args: str, files: dict | None = None) -> Path:
    """One clean ``snakemake -j2 *args`` run of the workflow (in a copy with ``files`` added,
    :func:`write_files`), made once per test session and shared by every test process
    (``pytest -n``): the first process that asks makes it under a file lock in the session's
    common temporary directory; the others wait for it. Read it, never write into it: a test
    that changes files, or runs snakemake there, works on :func:`private_copy`."""
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the directory every worker's basetemp sits in
    work, done = root / f"shared-{name}", root / f"shared-{name}.done"
    with open(root / f"shared-{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.is_file():
            if work.exists():
                shutil.rmtree(work)
            work.mkdir()
            write_files(copy_repo(work), files)
            snakemake(work, "-j2", *args)
            done.write_text("complete\n")
    return work


def private_copy(run: Path, dest: Path) -> Path:
    """A copy of a finished run (its files' times kept, so Snakemake sees it as up to date)."""
    shutil.copytree(run, dest, symlinks=True, ignore=shutil.ignore_patterns("__pycache__"))
    return dest
