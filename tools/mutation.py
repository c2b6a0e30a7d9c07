#!/usr/bin/env python3
"""Mutation testing of the code that carries a proof or a headline number (make mutation).

Runs mutmut (pinned in constraints.txt; configured in pyproject.toml ``[tool.mutmut]``)
on the functions listed in ``SCOPE`` (their files only) against the test files in ``TESTS``
(``CI_SCOPE`` and ``CI_TESTS`` with ``--ci``), in place of pyproject's defaults, then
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
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ALLOWLIST = REPO / "tools" / "mutation_equivalent.json"

# The functions whose every non-equivalent mutant must be killed, keyed by name (Class.method
# for methods), so that edits elsewhere in a module leave the scope valid:
# - the certificate's decisions: the decision rule, the obstacle condition, the sound actuator
#   row it recomputes on its own, its check on the certified rate bounds, the start premise;
# - the obstacle's separating functions, extents and containment margins (stt.core.separation);
# - the sufficient actuator reading (stt.core.actuator);
# - the Bernstein algebra the certified bounds rest on (stt.core.bernstein: basis, derivative, de
#   Casteljau split and restriction, hull bounds, the certified minimum's branch and bound,
#   the nonpositive set, the exact change of basis the baseline's tube is certified through);
# - the NLP's rows (eq. stts_opt): the rows both forms share (task_rows), the sampled and the
#   subdivision form's rows (_sampled_rows, _piece_rows), the variables' and the rows' layout
#   (__init__, _symbols, _Rows, _epigraph_slices), their bounds and tightening (_bounds), the
#   parameter vector (_Symbols.parameters, _params) and the avoidance rows on the pieces
#   (stt.methods.proposed.avoidance);
# - the effort figures (stt.analysis.effort), the claims' per-run verdicts (stt.analysis.claims) and the
#   claim evaluation (stt.studies.population.claims: the shares, tallies, reductions and intervals of C1..C5).
# Not here (docs/design.md "Mutation testing"): the certificate's other conditions, report
# wording and serialization, the NLP's solve loop (solve, polishing, refinement), IPOPT's
# settings (not mutated, pyproject.toml) and the population report's text.
SCOPE = {
    "stt.core.separation": ["axis_extents", "separating_functions", "box_margins"],
    "stt.analysis.effort": ["effort_rows", "effort_of", "peaks"],
    "stt.certificate.all_t": ["_decide", "_obstacle", "_sound_rhs", "_actuator", "_start_level"],
    "stt.core.actuator": ["saturation_level", "_vector", "condition_for", "_leak", "sound_reading",
                     "ActuatorCondition.need", "ActuatorCondition.margin"],
    "stt.core.bernstein": ["_as_points", "basis_matrix", "evaluate", "derivative", "elevate", "subdivide", "restrict",
                      "hull_bounds", "monomial_to_bernstein", "bernstein_to_monomial", "minimize_max", "_halve",
                      "minimize_each", "nonpositive_intervals"],
    "stt.methods.proposed.nlp": ["task_rows", "_Rows.add", "_Rows.bounds", "_Rows.slices", "_Symbols.parameters",
                                 "ProposedSynthesizer.__init__", "ProposedSynthesizer._symbols",
                                 "ProposedSynthesizer._sampled_rows", "ProposedSynthesizer._piece_rows",
                                 "ProposedSynthesizer._epigraph_slices", "ProposedSynthesizer._bounds",
                                 "ProposedSynthesizer._params"],
    "stt.methods.proposed.avoidance": ["avoidance_rows", "piece_matrices"],
    "stt.analysis.claims": ["_arrays", "within_limit", "exceeds_limit", "reduction", "reduction_holds", "reduced_effort",
                            "Judgement.verdict"],
    "stt.studies.population.claims": ["claims", "_certified", "_share", "_not_evaluated", "reduction_table", "_each_input",
                                      "_exits", "_bins", "_b", "_inputs", "_rows", "bootstrap", "_g",
                                      "Population.rows", "Population.feasible", "Population.share", "Population.interval",
                                      "PopulationClaim.unevaluated", "SubjectClaim.entries", "BaselineClaim.entries",
                                      "WithinLimit._judged", "WithinLimit.evaluate", "WithinLimit.extras",
                                      "ExceedsLimit.evaluate", "EffortReduction.entries", "EffortReduction.unevaluated",
                                      "EffortReduction.evaluate", "StaysInTube.evaluate", "BaselineCertified.evaluate"],
}
# The test files each run gives mutmut (it then runs, per mutant, only the tests that call
# the mutated function, up to the first failure). CI leaves out the three certificate tests
# that synthesize a tube or sample densely and the property tests of tests/test_bernstein.py
# (seconds each, and run whole for every mutant that survives); the fast files alone kill
# every non-equivalent mutant of CI_SCOPE.
FAST_TESTS = ["tests/test_certificate.py", "tests/test_effort.py", "tests/test_separation.py",
              "tests/test_actuator_rows.py", "tests/test_bernstein_exact.py", "tests/test_nlp_rows.py",
              "tests/test_claims_by_hand.py", "tests/test_claim_rules.py"]
# test_lazy_rows: the NLP built with a pair set (rows: lazy) is the only caller that gives one.
TESTS = FAST_TESTS + ["tests/test_bernstein.py", "tests/test_lazy_rows.py"]
# CI's subset (.ci/run, its own timed step): the functions a proved verdict or a headline
# figure rests on directly: the certificate's decisions, the obstacle's separating functions
# and containment margins its proof reads (the separation LPs), the effort figures, the branch
# and bound behind the certified lower bounds (hull bounds, halving, the certified minimum),
# the avoidance rows the proof of a piece's clearance reads, the NLP's rows both forms share and
# the subdivision form's rows on the pieces, their bounds and tightening (the strict feasibility
# a returned tube is judged by) and the parameter vector, the claims' per-run verdicts, and the
# claims' shares, per-input test, exit counts and effort reductions. The rest of SCOPE (the
# NLP's layout and its sampled form, the actuator reading, the Bernstein algebra's other
# functions and the nonpositive set, each claim's verdict, the bootstrap intervals and the rest
# of the claim evaluation) is enforced by make mutation only (docs/design.md "Mutation testing"
# gives the counts and the cost).
CI_SCOPE = {
    "stt.certificate.all_t": SCOPE["stt.certificate.all_t"],
    "stt.core.separation": SCOPE["stt.core.separation"],
    "stt.analysis.effort": SCOPE["stt.analysis.effort"],
    "stt.core.bernstein": ["hull_bounds", "_halve", "minimize_max"],
    "stt.methods.proposed.avoidance": ["avoidance_rows"],
    "stt.methods.proposed.nlp": ["task_rows", "ProposedSynthesizer._piece_rows", "ProposedSynthesizer._bounds",
                                 "_Symbols.parameters", "ProposedSynthesizer._params"],
    "stt.analysis.claims": SCOPE["stt.analysis.claims"],
    "stt.studies.population.claims": ["_share", "_each_input", "_exits", "reduction_table"],
}
_SLOW = ["test_certified_bounds_bracket_dense_samples", "test_published_tube_obstacles_clear_with_brute_force_agreement",
         "test_proposed_synthesis_passes_every_condition"]
CI_TESTS = FAST_TESTS + [arg for name in _SLOW for arg in ("--deselect", f"tests/test_certificate.py::{name}")]

# mutmut (pinned) run in this process with the scope's files and tests in place of
# pyproject.toml's defaults; pytest's plugin autoload is off (PYTEST_DISABLE_PLUGIN_AUTOLOAD)
# because scanning the installed distributions for plugins is half of each mutant's cost.
_LAUNCH = """
import dataclasses, json, sys
import mutmut.configuration as configuration
import mutmut.__main__ as cli
override = json.loads(sys.argv[1])
configuration._config = dataclasses.replace(configuration._load_config(), **override)
sys.argv = ["mutmut", "run", *sys.argv[2:]]
cli.cli()
"""

# test failure, pytest internal error, a crash or a timeout of the mutated code (mutmut's -24): all detected
KILLED = {1, 3, -11, -9, -24, 36}
SURVIVED = {0}


def _mangled(fn: str) -> str:
    """mutmut's name of a function (``x_f``) or a method ``Class.m`` (``xǁClassǁm``)."""
    return "xǁ" + "ǁ".join(fn.split(".")) if "." in fn else f"x_{fn}"


def _patterns(scope: dict[str, list[str]]) -> list[str]:
    return [f"{mod}.{_mangled(fn)}__mutmut_*" for mod, fns in scope.items() for fn in fns]


def _norm(line: str) -> str:
    return " ".join(line.split())


_DEF = re.compile(r"(\s*)def (x(?:_|ǁ)\w+?(?:ǁ\w+)?__mutmut_(?:orig|\d+))\(")


def _variants(module: str) -> dict[str, str]:
    """Source text of every function or method variant in the mutated copy of ``module``, by name."""
    text = (REPO / "mutants" / (module.replace(".", "/") + ".py")).read_text()
    out, name, indent, buf = {}, None, "", []
    for line in text.splitlines():
        m = _DEF.match(line)
        ends = name and line.strip() and len(line) - len(line.lstrip()) <= len(indent)
        if m or ends:
            if name:
                out[name] = "\n".join(buf)
            name, indent, buf = (m.group(2), m.group(1), [line]) if m else (None, "", [])
        elif name:
            buf.append(line)
    if name:
        out[name] = "\n".join(buf)
    return out


def _function(local: str) -> str:
    """``Class.m`` or ``f`` of a mutant's local name ``xǁClassǁm__mutmut_3`` or ``x_f__mutmut_3``."""
    base = re.match(r"(.+)__mutmut_(?:orig|\d+)$", local).group(1)
    return ".".join(base[2:].split("ǁ")) if base.startswith("xǁ") else base[2:]


def _describe(module: str, key: str, variants: dict[str, str]) -> dict:
    """``{function, before, after}`` of one mutant: the lines that differ from the original."""
    local = key.rsplit(".", 1)[1]
    fn = _function(local)
    orig_name = f"{_mangled(fn)}__mutmut_orig"
    orig = variants[orig_name].replace(orig_name, fn).splitlines()
    mut = variants[local].replace(local, fn).splitlines()
    before, after = [], []
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(a=orig, b=mut, autojunk=False).get_opcodes():
        if tag != "equal":
            before += orig[i1:i2]
            after += mut[j1:j2]
    return {"module": module, "function": fn, "before": _norm(" ".join(before)), "after": _norm(" ".join(after))}


def _mutmut(scope: dict[str, list[str]], tests: list[str], max_children: int) -> subprocess.CompletedProcess:
    override = {"only_mutate": sorted(f"stt/{mod.split('.', 1)[1].replace('.', '/')}.py" for mod in scope),
                "pytest_add_cli_args_test_selection": tests}
    env = dict(os.environ, PYTEST_DISABLE_PLUGIN_AUTOLOAD="1")
    return subprocess.run([sys.executable, "-c", _LAUNCH, json.dumps(override), "--max-children", str(max_children),
                           *_patterns(scope)], cwd=REPO, capture_output=True, text=True, env=env)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ci", action="store_true", help="only the CI subset")
    ap.add_argument("--max-children", type=int, default=2)
    ap.add_argument("--report-only", action="store_true", help="check the verdicts of the last run, run nothing")
    ap.add_argument("--module", help="only this module of the scope (e.g. stt.analysis.claims)")
    args = ap.parse_args()
    scope = CI_SCOPE if args.ci else SCOPE
    if args.module:
        if args.module not in scope:
            ap.error(f"--module: {args.module} is not in the scope ({', '.join(scope)})")
        scope = {args.module: scope[args.module]}

    start = time.monotonic()
    if not args.report_only:
        shutil.rmtree(REPO / "mutants", ignore_errors=True)  # no cached verdicts: every mutant is run
    tests = CI_TESTS if args.ci else TESTS
    proc = None if args.report_only else _mutmut(scope, tests, args.max_children)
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
    per_module: dict[str, dict[str, int]] = {}
    for module, fns in scope.items():
        meta = json.loads((REPO / "mutants" / (module.replace(".", "/") + ".py.meta")).read_text())
        variants = _variants(module)
        mine = per_module.setdefault(module, {"total": 0, "killed": 0, "equivalent": 0})
        for key, code in sorted(meta["exit_code_by_key"].items()):
            if not re.search(r"__mutmut_\d+$", key) or _function(key.rsplit(".", 1)[1]) not in fns:
                continue
            counts["total"] += 1
            mine["total"] += 1
            if code in KILLED:
                counts["killed"] += 1
                mine["killed"] += 1
                continue
            d = _describe(module, key, variants)
            ident = (d["module"], d["function"], d["before"], d["after"])
            if code in SURVIVED and ident in allow_keys:
                counts["equivalent"] += 1
                mine["equivalent"] += 1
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
    for module, c in per_module.items():
        print(f"    {module}: {c['total']} mutants, {c['killed']} killed, {c['equivalent']} equivalent")
    for line in bad:
        print("NOT KILLED " + line)
    for k in sorted(stale):
        print(f"STALE allowlist entry (no such surviving mutant): {k}")
    return 0 if not bad and not stale else 1


if __name__ == "__main__":
    sys.exit(main())
