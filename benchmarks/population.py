"""Cost of a population: `snakemake -jN --configfile <spec>` on the first ``--size``
environments of a population spec, from empty results/, in a temporary copy of the repository.

Run from the repository root::

    .venv/bin/python benchmarks/population.py                      # 50 environments of paper.yaml, -j2
    .venv/bin/python benchmarks/population.py --size 1000          # the whole target
    .venv/bin/python benchmarks/population.py --spec config/populations/small.yaml --size 40

Prints the wall time, the number of environments, jobs and (environment, method) pairs,
the wall time per environment, from ``timings.csv`` the in-process cost per method
(synthesis, certificate, simulation with its MCAP logs, saturated disturbance runs) split
by feasible and infeasible syntheses, the one-off start-up (parse + job start), the load
average during the run, and the extrapolation to 1,000 environments against the 15-minute
target. The last line is JSON. Times, not assertions: the machine is shared, so read them
as measurements taken at the printed load.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import yaml

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
TARGET_ENVS, TARGET_S = 1000, 15 * 60.0


def copy_repo(dest: Path) -> None:
    for name in ("Snakefile", "config", "workflow", "profiles", "reference"):
        src = REPO / name
        (shutil.copytree(src, dest / name) if src.is_dir() else shutil.copy2(src, dest / name))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spec", default="config/populations/paper.yaml")
    ap.add_argument("--size", type=int, default=50, help="environments (the first N of the spec's seed)")
    ap.add_argument("--jobs", "-j", type=int, default=2)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="stt-bench-population-") as tmp:
        work = Path(tmp)
        copy_repo(work)
        spec = yaml.safe_load((work / args.spec).read_text())
        spec["population"]["size"] = args.size
        (work / "bench.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
        name = spec["population"]["name"]
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        proc = subprocess.run([str(SNAKEMAKE), f"-j{args.jobs}", "--configfile", "bench.yaml"], cwd=work,
                              capture_output=True, text=True)
        wall = time.perf_counter() - t0
        load1 = os.getloadavg()[0]
        if proc.returncode != 0:
            sys.exit(f"snakemake failed:\n{proc.stderr[-3000:]}")
        t = pd.read_csv(work / f"results/populations/{name}/timings.csv")
        s = pd.read_csv(work / f"results/populations/{name}/summary.csv")
        jobs = len(list((work / f"results/populations/{name}/jobs").glob("*.log")))
    t = t.merge(s[["env", "method", "feasible"]], on=["env", "method"])
    in_process = float(t["total_s"].sum())
    per_env = wall / args.size
    print(f"population {name}: {args.size} environments, {len(t)} (environment, method) pairs, {jobs} jobs, -j{args.jobs}")
    print(f"wall time {wall:.1f} s = {per_env:.2f} s per environment; in-process work {in_process:.1f} s "
          f"({in_process / args.size:.2f} s per environment on one core)")
    print(f"load average (1 min) {load0:.1f} before, {load1:.1f} after, on {os.cpu_count()} cores")
    cols = ["synthesis_s", "certify_s", "simulate_s", "robustness_s", "total_s"]
    by = t.groupby(["method", "feasible"])[cols].mean().round(3)
    by["count"] = t.groupby(["method", "feasible"]).size()
    with pd.option_context("display.width", 160):
        print("mean seconds per (environment, method), by whether the synthesis was feasible:")
        print(by.to_string())
        share = (t.groupby("method")["total_s"].sum() / in_process).round(3).sort_values(ascending=False)
        print("share of the in-process work by method:")
        print(share.to_string())
    parts = {c: float(t[c].sum() / in_process) for c in cols[:-1]}
    print("share by step: " + ", ".join(f"{k.removesuffix('_s')} {v:.0%}" for k, v in parts.items()))
    overhead = wall - in_process / args.jobs
    projected = TARGET_ENVS * in_process / args.size / args.jobs + max(overhead, 0.0)
    print(f"start-up and scheduling (wall - work / jobs): {overhead:.1f} s")
    print(f"projected for {TARGET_ENVS} environments with -j{args.jobs}: {projected / 60:.1f} min "
          f"(target {TARGET_S / 60:.0f} min: ratio {projected / TARGET_S:.2f})")
    print(json.dumps({"environments": args.size, "jobs": args.jobs, "wall_s": round(wall, 2),
                      "per_environment_s": round(per_env, 3), "in_process_s": round(in_process, 2),
                      "projected_1000_s": round(projected, 1), "target_s": TARGET_S, "load_before": round(load0, 2),
                      "load_after": round(load1, 2), "share_by_step": {k: round(v, 3) for k, v in parts.items()}}))


if __name__ == "__main__":
    main()
