"""Wall time of the paper workflow: `snakemake -j2` from empty results/ and
paper_figures/, then a rerun with nothing changed, in a temporary copy of the repo.

Prints both times, the number of jobs, and their ratio; the last line is JSON:
{"full_run_s": ..., "noop_rerun_s": ..., "jobs": ...}. Times, not assertions: the
machine is shared, so read them as measurements.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def run(workdir: Path, *args: str) -> tuple[float, str]:
    t0 = time.perf_counter()
    proc = subprocess.run([str(SNAKEMAKE), *args], cwd=workdir, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(f"snakemake {' '.join(args)} failed:\n{proc.stderr[-3000:]}")
    return elapsed, proc.stdout + proc.stderr


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="stt-bench-") as tmp:
        work = Path(tmp)
        for name in ("Snakefile", "config", "workflow", "profiles", "reference"):
            src = REPO / name
            (shutil.copytree(src, work / name) if src.is_dir() else shutil.copy2(src, work / name))
        full, log = run(work, "-j2")
        jobs = re.findall(r"(\d+) of (\d+) steps \(100%\) done", log)
        noop, _ = run(work, "-j2")
    n_jobs = int(jobs[-1][1]) if jobs else -1
    print(f"full run from empty results/ and paper_figures/: {full:.1f} s for {n_jobs} jobs ({full / max(n_jobs, 1):.2f} s per job)")
    print(f"rerun with nothing changed: {noop:.1f} s ({full / noop:.0f}x faster than the full run)")
    print(json.dumps({"full_run_s": round(full, 2), "noop_rerun_s": round(noop, 2), "jobs": n_jobs}))


if __name__ == "__main__":
    main()
