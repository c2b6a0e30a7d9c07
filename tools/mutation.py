#!/usr/bin/env python3
"""Mutation testing of the code that carries a proof or a headline number (make mutation).

Runs mutmut (pinned in constraints.txt; configured in pyproject.toml ``[tool.mutmut]``)
on the functions listed in ``SCOPE`` against the targeted test files named there, then
fails unless every surviving mutant is in ``tools/mutation_equivalent.json``: the
mutants that no test can kill because they do not change what the function computes
(each entry says why; docs/design.md "Mutation testing"). A new survivor, a stale
allowlist entry, a timeout or a mutant no test reaches fails the run.

Entries are keyed by the function and the changed source line (before and after, with
whitespace collapsed), not by mutmut's mutant number, so they survive edits elsewhere
in the function.

    python tools/mutation.py           every function in SCOPE
    python tools/mutation.py --ci      the subset CI runs (CI_SCOPE)
"""

from __future__ import annotations

import argparse
import difflib
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ALLOWLIST = REPO / "tools" / "mutation_equivalent.json"
MUTMUT = Path(sys.executable).parent / "mutmut"

# The functions whose every non-equivalent mutant must be killed: the obstacle's
# separating functions, extents and containment margins, the decision rule and the
# obstacle condition, and the effort figures. Not here yet (docs/design.md "Mutation
# testing"): stt.bernstein (the certified minimum's branch and bound still has surviving
# mutants), the other certificate conditions, report wording and serialization, certify's
# argument validation, and _rates/_actuator (the actuator condition, being rewritten).
SCOPE = {
    "stt.separation": ["axis_extents", "separating_functions", "box_margins"],
    "stt.effort": ["effort_rows", "effort_of", "peaks"],
    "stt.certificate": ["_decide", "_obstacle"],
}
CI_SCOPE = SCOPE

# test failure, pytest internal error, a crash or a timeout of the mutated code (mutmut's -24): all detected
KILLED = {1, 3, -11, -9, -24, 36}
SURVIVED = {0}


def _patterns(scope: dict[str, list[str]]) -> list[str]:
    return [f"{mod}.x_{fn}__mutmut_*" for mod, fns in scope.items() for fn in fns]


def _norm(line: str) -> str:
    return " ".join(line.split())


def _variants(module: str) -> dict[str, str]:
    """Source text of every function variant in the mutated copy of ``module``, by name."""
    text = (REPO / "mutants" / (module.replace(".", "/") + ".py")).read_text()
    out, name, buf = {}, None, []
    for line in text.splitlines():
        m = re.match(r"def (x_\w+__mutmut_(?:orig|\d+))\(", line)
        if m or (name and re.match(r"\S", line) and not line.startswith("def ")):
            if name:
                out[name] = "\n".join(buf)
            name, buf = (m.group(1), [line]) if m else (None, [])
        elif name:
            buf.append(line)
    if name:
        out[name] = "\n".join(buf)
    return out


def _describe(module: str, key: str, variants: dict[str, str]) -> dict:
    """``{function, before, after}`` of one mutant: the lines that differ from the original."""
    local = key.rsplit(".", 1)[1]
    fn = re.match(r"x_(\w+)__mutmut_\d+$", local).group(1)
    orig = variants[f"x_{fn}__mutmut_orig"].replace(f"x_{fn}__mutmut_orig", fn).splitlines()
    mut = variants[local].replace(local, fn).splitlines()
    before, after = [], []
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(a=orig, b=mut, autojunk=False).get_opcodes():
        if tag != "equal":
            before += orig[i1:i2]
            after += mut[j1:j2]
    return {"module": module, "function": fn, "before": _norm(" ".join(before)), "after": _norm(" ".join(after))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ci", action="store_true", help="only the CI subset")
    ap.add_argument("--max-children", type=int, default=2)
    ap.add_argument("--report-only", action="store_true", help="check the verdicts of the last run, run nothing")
    args = ap.parse_args()
    scope = CI_SCOPE if args.ci else SCOPE

    start = time.monotonic()
    if not args.report_only:
        shutil.rmtree(REPO / "mutants", ignore_errors=True)  # no cached verdicts: every mutant is run
    proc = subprocess.run([str(MUTMUT), "run", "--max-children", str(args.max_children), *_patterns(scope)],
                          cwd=REPO, capture_output=True, text=True) if not args.report_only else None
    elapsed = time.monotonic() - start
    if proc is not None and proc.returncode != 0:
        sys.stderr.write(proc.stdout[-4000:] + proc.stderr[-4000:])
        print(f"mutation: mutmut run failed (exit {proc.returncode})", file=sys.stderr)
        return 1

    allow = json.loads(ALLOWLIST.read_text())["equivalent"]
    allow_keys = {(e["module"], e["function"], _norm(e["before"]), _norm(e["after"])) for e in allow}
    counts = {"total": 0, "killed": 0, "equivalent": 0}
    bad: list[str] = []
    seen: set[tuple] = set()
    for module, fns in scope.items():
        meta = json.loads((REPO / "mutants" / (module.replace(".", "/") + ".py.meta")).read_text())
        variants = _variants(module)
        for key, code in sorted(meta["exit_code_by_key"].items()):
            match = re.match(r".*\.x_(\w+)__mutmut_\d+$", key)  # methods (xǁClassǁname) are not in SCOPE
            if not match or match.group(1) not in fns:
                continue
            counts["total"] += 1
            if code in KILLED:
                counts["killed"] += 1
                continue
            d = _describe(module, key, variants)
            ident = (d["module"], d["function"], d["before"], d["after"])
            if code in SURVIVED and ident in allow_keys:
                counts["equivalent"] += 1
                seen.add(ident)
                continue
            status = "survived" if code in SURVIVED else f"exit code {code} (not run, no test, or timeout)"
            bad.append(f"{key}: {status}\n    - {d['before']}\n    + {d['after']}")
    in_scope = {(m, f) for m, fns in scope.items() for f in fns}
    stale = [k for k in allow_keys - seen if (k[0], k[1]) in in_scope]
    nonequiv = counts["total"] - counts["equivalent"]
    rate = counts["killed"] / nonequiv if nonequiv else 1.0
    print(f"mutation: {counts['total']} mutants, {counts['killed']} killed, {counts['equivalent']} equivalent "
          f"(allowlisted), kill rate {rate:.1%} of the non-equivalent ones, {elapsed:.0f} s")
    for line in bad:
        print("NOT KILLED " + line)
    for k in sorted(stale):
        print(f"STALE allowlist entry (no such surviving mutant): {k}")
    return 0 if not bad and not stale else 1


if __name__ == "__main__":
    sys.exit(main())
