"""The workflow through profiles/slurm on a real SLURM cluster gives the local run's bytes.

The cluster is a single node on localhost (tests/cluster/slurm-local.sh: munge,
slurmctld and slurmd from Debian's packages, no accounting). .ci/run starts it before
the suite; otherwise the first test here starts it, which needs root and apt-get, and
stops it afterwards. Without root or a package mirror the tests skip, saying which.
To add a run, add it to CLUSTER_RUNS; the local run it is compared with is the session's shared
run of the same arguments (the sweep tests read the tiny sweep's too).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from workflow_helpers import (
    REPO,
    SNAKEMAKE,
    TINY_SWEEP_ARGS,
    TINY_SWEEP_FILES,
    cluster_extra_env,
    copy_repo,
    shared_run,
    write_files,
)

pytestmark = [pytest.mark.cluster, pytest.mark.workflow]

SCRIPT = REPO / "tests" / "cluster" / "slurm-local.sh"

#: id -> (snakemake's arguments, the files the copy gets: relative path -> YAML document).
CLUSTER_RUNS = {
    "tiny-sweep": (TINY_SWEEP_ARGS, TINY_SWEEP_FILES),
}

#: Outputs that record how long something took, or which host ran it: not compared.
NOT_COMPARED = ("timings.csv", "/jobs/", "/benchmarks/")


def _cluster(action: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", str(SCRIPT), action], capture_output=True, text=True)


@pytest.fixture(scope="module")
def slurm():
    """An idle local SLURM node: the one already running, or one started (and stopped) here."""
    if _cluster("status").returncode == 0:
        yield "running"
        return
    started = _cluster("start")
    if started.returncode == 2:
        pytest.skip(f"no local SLURM cluster: {started.stderr.strip()}")
    assert started.returncode == 0, f"slurm-local.sh start failed:\n{started.stdout}\n{started.stderr}"
    try:
        yield "started"
    finally:
        _cluster("stop")


def _mkdir(path: Path) -> Path:
    path.mkdir()
    return path


def _outputs(work: Path) -> dict[str, bytes]:
    files = sorted(p for p in (work / "results").rglob("*") if p.is_file())
    rels = [p.relative_to(work).as_posix() for p in files]
    return {rel: (work / rel).read_bytes() for rel in rels if not any(part in "/" + rel for part in NOT_COMPARED)}


@pytest.mark.parametrize("name", list(CLUSTER_RUNS))
def test_cluster_run_is_byte_identical_to_the_local_run(slurm, tmp_path, tmp_path_factory, name):
    env = cluster_extra_env()
    args, files = CLUSTER_RUNS[name]
    on_cluster = write_files(copy_repo(_mkdir(tmp_path / "slurm")), files)
    # The first status check after 2 s, not the profile's 40 s: the jobs here take seconds.
    cluster_run = subprocess.Popen([str(SNAKEMAKE), "--profile", "profiles/slurm", "--slurm-init-seconds-before-status-checks",
                                    "2", *args], cwd=on_cluster, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                   env=env)
    try:
        # The local run (made here, or by the sweep tests) goes on while the cluster run waits
        # for SLURM's status checks (most of its time).
        local = shared_run(tmp_path_factory, name, *args, files=files)
    finally:
        text = cluster_run.communicate()[0]
    assert cluster_run.returncode == 0, text[-4000:]
    submitted = text.count("has been submitted with SLURM jobid")
    assert submitted >= 1, text[-3000:]
    cluster_files, local_files = _outputs(on_cluster), _outputs(local)
    assert sorted(cluster_files) == sorted(local_files)
    differ = [rel for rel in local_files if cluster_files[rel] != local_files[rel]]
    assert not differ, f"differ between the SLURM and the local run: {differ}"
    assert len(local_files) > 10


def test_profile_asks_squeue_which_works_without_accounting():
    text = (REPO / "profiles/slurm/config.yaml").read_text()
    assert "\nslurm-status-command: squeue\n" in text
    assert "slurm-status-command: sacct" in text  # the documented switch for a site with accounting
