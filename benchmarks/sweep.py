"""Wall time of a batched sweep: `snakemake -j2 --configfile config/sweeps/<name>.yaml` from
empty results/, in a temporary copy of the repository.

Run from the repository root::

    .venv/bin/python benchmarks/sweep.py                 # config/sweeps/u_max_x_K.yaml
    .venv/bin/python benchmarks/sweep.py u_max --jobs 2  # another sweep
    .venv/bin/python benchmarks/sweep.py --batch-size 8  # the same grid, other batching

Prints the wall time, the number of (point, method) pairs and jobs, the wall time per
pair, and from ``timings.csv`` where a pair's in-process time goes (synthesis solve,
certificate, simulation with its MCAP log) and the one-off NLP builds; then the ratio to
the 60 s budget of the 64-point u_max x K sweep. The last line is JSON. Times, not
assertions: the machine is shared, so read them as measurements.
"""

from __future__ import annotations

import argparse
import json
import re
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
BUDGET_S = 60.0


def copy_repo(dest: Path) -> None:
    for name in ("Snakefile", "config", "workflow", "profiles", "reference"):
        src = REPO / name
        (shutil.copytree(src, dest / name) if src.is_dir() else shutil.copy2(src, dest / name))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep", nargs="?", default="u_max_x_K", help="name of config/sweeps/<name>.yaml")
    ap.add_argument("--jobs", "-j", type=int, default=2)
    ap.add_argument("--batch-size", type=int, default=None, help="override sweep.batch_size")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="stt-bench-sweep-") as tmp:
        work = Path(tmp)
        copy_repo(work)
        spec_path = work / "config" / "sweeps" / f"{args.sweep}.yaml"
        spec = yaml.safe_load(spec_path.read_text())
        if args.batch_size is not None:
            spec["sweep"]["batch_size"] = args.batch_size
            spec_path.write_text(yaml.safe_dump(spec))
        name = spec["sweep"]["name"]
        t0 = time.perf_counter()
        proc = subprocess.run([str(SNAKEMAKE), f"-j{args.jobs}", "--configfile", str(spec_path)], cwd=work,
                              capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            sys.exit(f"snakemake failed:\n{proc.stderr[-3000:]}")
        steps = re.findall(r"(\d+) of (\d+) steps \(100%\) done", proc.stdout + proc.stderr)
        timings = pd.read_csv(work / "results" / "sweeps" / name / "timings.csv")
        summary = pd.read_csv(work / "results" / "sweeps" / name / "summary.csv")
    pairs = len(timings)
    points = summary["point"].nunique()
    batches = timings["batch"].nunique()
    jobs = int(steps[-1][1]) if steps else -1
    inproc = timings[["synthesis_solve_s", "certify_s", "simulate_s", "total_s"]].sum()
    builds = timings.loc[timings["solver_built"], "synthesis_build_s"].sum()
    print(f"sweep {name}: {points} points, {pairs} (point, method) pairs, batch size {spec['sweep'].get('batch_size', 8)}, "
          f"{batches} batch jobs, {jobs} jobs in all, -j{args.jobs}")
    print(f"wall time from empty results/: {wall:.1f} s ({wall / pairs * 1000:.0f} ms per pair, wall)")
    print(f"in-process per pair: {inproc['total_s'] / pairs * 1000:.0f} ms = synthesis {inproc['synthesis_solve_s'] / pairs * 1000:.0f}"
          f" + certificate {inproc['certify_s'] / pairs * 1000:.0f} + simulation and MCAP log {inproc['simulate_s'] / pairs * 1000:.0f}"
          f" (+ rest); NLP builds {builds:.2f} s in all")
    print(f"feasible pairs: {int(summary['feasible'].sum())} of {pairs}")
    if name == "u_max_x_K":
        print(f"budget: {wall:.1f} s of {BUDGET_S:.0f} s ({wall / BUDGET_S:.2f} of the budget)")
    print(json.dumps({"sweep": name, "wall_s": round(wall, 2), "pairs": pairs, "jobs": jobs,
                      "ms_per_pair_wall": round(wall / pairs * 1000, 1),
                      "ms_per_pair_in_process": round(inproc["total_s"] / pairs * 1000, 1)}))


if __name__ == "__main__":
    main()
