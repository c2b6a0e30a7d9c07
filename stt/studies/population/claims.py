"""The paper's claims over a population: one class per claim, with its shares, intervals and worst cases.

Claims, read per environment (docs/design.md section 11): C1-C3 are the paper's (Section
Comparison and abstract), judged per run by the same [`stt.analysis.claims`][stt.analysis.claims]
objects as the reproduction report and the claim-robustness study judge them; C4 and C5 are
this project's checks:

* **C1** the proposed tube is tracked within ``u_max`` for the whole run by the
  unsaturated PPC (``max_i peak |u_i| / u_max,i <= 1``; a run that left its tube within
  ``u_max`` is undetermined, ``undetermined_tube_exit``), per alpha mode;
* **C2** the Das et al. tube needs more than ``u_max`` (some axis' peak above it), per variant;
* **C3** the effort reduction ``1 - sum_sq(proposed) / sum_sq(das)`` (total and per input),
  as a distribution, and the share meeting "about 50 %" read as ``>= 40 %`` total and
  ``>= 30 %`` on each input, per (alpha mode, variant);
* **C4** the saturated PPC keeps the robot in the proposed tube under every disturbance
  bounded by ``d_up`` that was tried (random and worst case), per alpha mode; for an N-th
  order cascade a run whose stage error left its funnel counts as an exit (the guarantee's
  premise failed), and is also counted on its own;
* **C5** the Das et al. tube passes the all-t certificate, per variant, with its failures split
  into "meets an obstacle between samples" and "fails the actuator row".

A claim is a [`PopulationClaim`][stt.studies.population.claims.PopulationClaim]: its statement
and source, the entries it is evaluated on (methods, or subject-baseline pairs), its
evaluation, its failing environments, its report section and its gallery. ``CLAIM_SET`` is
the population's claims in report order; a new claim is one class added to it.

Every environment is counted. A claim is evaluated where its inputs exist (``n``, the
denominator); the others are tallied by status (``infeasible:<solver status>``,
``tube_exit``, ``funnel_exit``, ...), never dropped. A claim whose methods the population
does not run (e.g. no Das et al. variant) is listed under ``not_evaluated`` with the reason.
Any number of inputs: "each input" is every ``u<i>`` column of the summary. Shares and
medians carry a percentile bootstrap 95 % interval (``n`` resamples of the environments,
seeded: the same table gives the same interval).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any, ClassVar, Mapping, NamedTuple, Sequence

import numpy as np
import pandas as pd

from ...analysis.claims import (
    EFFORT_REDUCTION,
    EXCEEDS_LIMIT,
    REDUCTION_EACH_MIN,
    REDUCTION_TOTAL_MIN,
    WITHIN_LIMIT,
    Claim,
    reduction,
    reduction_holds,
)
from .methods import BASELINE, SUBJECT
from .study import DAS_METHODS, PROPOSED_METHODS

__all__ = ["bootstrap", "claims", "claims_document", "worst_environments", "reduction_table", "gallery_key",
           "PopulationClaim", "SubjectClaim", "BaselineClaim", "Population", "Entry", "CLAIM_SET", "CLAIMS", "SOURCES", "GALLERY", "CERTIFIED",
           "percent", "tally"]

#: The key of claims.json (a published format, docs/design.md section 11) that counts the
#: subject's tubes passing the all-t certificate; it keeps its name whichever method is the subject.
CERTIFIED = "proposed_certified"


def _g(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(f"{float(v):.6g}")


def bootstrap(values: Sequence[float], *, stat: str, n: int, seed: int) -> dict:
    """``stat`` (``mean`` of 0/1 values = a share, or ``median``) with a percentile bootstrap 95 % interval."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return {"value": None, "ci95": [None, None], "n": 0}
    f = np.mean if stat == "mean" else np.median
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, x.size, size=(n, x.size))
    boots = f(x[idx], axis=1)
    lo, hi = np.percentile(boots, [2.5, 97.5])
    return {"value": _g(f(x)), "ci95": [_g(lo), _g(hi)], "n": int(x.size)}


def _b(x):
    """A CSV cell read as a bool (pandas reads True/False, or strings from a text read)."""
    return x is True or x == "True" or (isinstance(x, (bool, np.bool_)) and bool(x))


def _rows(table: pd.DataFrame, method: str) -> pd.DataFrame:
    return table[table["method"] == method].set_index("env")


def _not_evaluated(rows: pd.DataFrame) -> dict:
    out: dict[str, int] = {}
    for r in rows.itertuples():
        key = f"infeasible:{r.status}" if not _b(r.feasible) else str(r.sim_status)
        out[key] = out.get(key, 0) + 1
    return dict(sorted(out.items()))


def _share(flags: pd.Series, rows: pd.DataFrame, n_envs: int, spec_boot: tuple[int, int], **extra) -> dict:
    n, seed = spec_boot
    doc = bootstrap(flags.astype(float).to_numpy(), stat="mean", n=n, seed=seed)
    doc.update(holds=int(flags.sum()), of=int(len(flags)), environments=n_envs,
               not_evaluated=_not_evaluated(rows.drop(index=flags.index)), **extra)
    return doc


def _inputs(table: pd.DataFrame) -> list[str]:
    """The inputs of a summary table, ``u1 .. um`` (from its ``u<i>_sum_sq`` columns)."""
    m = sum(1 for c in table.columns if c.startswith("u") and c.endswith("_sum_sq"))
    return [f"u{i + 1}" for i in range(m)]


def reduction_table(table: pd.DataFrame, proposed: str, das: str) -> pd.DataFrame:
    """Per environment where both runs completed: reductions (total and per input ``u1 .. um``)."""
    p, d = _rows(table, proposed), _rows(table, das)
    both = [e for e in p.index if e in d.index and _b(p.at[e, "feasible"]) and _b(d.at[e, "feasible"])
            and p.at[e, "sim_status"] == "completed" and d.at[e, "sim_status"] == "completed"]
    inputs = _inputs(table)
    out = []
    for e in both:
        total, each = reduction([float(p.at[e, f"{u}_sum_sq"]) for u in inputs], [float(d.at[e, f"{u}_sum_sq"]) for u in inputs])
        out.append({"env": e, "reduction_total": float(total), **{f"reduction_{u}": float(v) for u, v in zip(inputs, each)}})
    return pd.DataFrame(out, columns=["env", "reduction_total"] + [f"reduction_{u}" for u in inputs])


def _reduction_columns(red: pd.DataFrame) -> list[str]:
    return [c for c in red.columns if c.startswith("reduction_u")]


def _each_input(red: pd.DataFrame, threshold: float) -> pd.Series:
    """Whether every input's reduction reaches ``threshold``, per environment."""
    return (red[_reduction_columns(red)] >= threshold).all(axis=1)


def _exits(rows: pd.DataFrame) -> pd.Series:
    """Disturbance runs of each tube that did not complete (tube or funnel exits)."""
    return rows["mc_random_exits"].astype(int) + rows["mc_worst_exits"].astype(int)


def _bins(overlap: pd.Series) -> pd.Series:
    edges = [-np.inf, 0.0, 0.25, 0.5, np.inf]
    labels = ["0 (straight line clear)", "(0, 0.25] m", "(0.25, 0.5] m", "> 0.5 m"]
    return pd.cut(overlap.astype(float), bins=edges, labels=labels)


def percent(doc: Mapping | None, fmt: str = "{:.0%}") -> str:
    """A bootstrap entry as ``value [lo, hi]`` (``n/a`` without a value)."""
    if not doc or doc.get("value") is None:
        return "n/a"
    lo, hi = doc["ci95"]
    return f"{fmt.format(doc['value'])} [{fmt.format(lo)}, {fmt.format(hi)}]"


def tally(d: Mapping) -> str:
    """A tally by status as ``status count, ...`` (``none`` when empty)."""
    return ", ".join(f"{k} {v}" for k, v in d.items()) or "none"


def _ended(status: str) -> str:
    """How a run that did not complete ended, for a gallery caption."""
    return {"completed": "", "tube_exit": ", left its tube", "funnel_exit": ", left a stage's funnel"}.get(
        str(status), f", {status}")


@dataclass(frozen=True)
class Population:
    """A population's summary table (one row per environment and method), read for judging."""

    table: pd.DataFrame
    bootstrap_n: int
    bootstrap_seed: int

    @cached_property
    def environments(self) -> int:
        return int(self.table["env"].nunique())

    @cached_property
    def methods(self) -> list[str]:
        return list(dict.fromkeys(self.table["method"]))

    @property
    def subjects(self) -> list[str]:
        """The population's methods of the subject's kind (its variants included), in registry order."""
        return [m for m in PROPOSED_METHODS if m in self.methods]

    @property
    def baselines(self) -> list[str]:
        """The population's methods of the baseline's kind, in registry order."""
        return [d for d in DAS_METHODS if d in self.methods]

    @cached_property
    def inputs(self) -> list[str]:
        return _inputs(self.table)

    @cached_property
    def cascade(self) -> bool:
        """An N >= 2 population (stt.studies.population.study.row_columns)."""
        return "mc_funnel_exits" in self.table.columns

    def rows(self, method: str) -> pd.DataFrame:
        return _rows(self.table, method)

    def feasible(self, method: str) -> pd.DataFrame:
        """The rows of ``method`` whose synthesis succeeded."""
        rows = self.rows(method)
        return rows[[_b(v) for v in rows["feasible"]]]

    def share(self, flags: pd.Series, method: str, **extra) -> dict:
        """The share of ``flags`` (indexed by environment) with its interval and the tally of the rest."""
        return _share(flags, self.rows(method), self.environments, (self.bootstrap_n, self.bootstrap_seed), **extra)

    def interval(self, values, stat: str = "mean") -> dict:
        return bootstrap(values, stat=stat, n=self.bootstrap_n, seed=self.bootstrap_seed)


class Entry(NamedTuple):
    """What a claim is evaluated on: a method, or a subject and the baseline it is compared with."""

    label: str
    method: str
    baseline: str | None = None


class PopulationClaim:
    """A claim over a population. Subclasses set ``claim`` (key, statement, source) and
    implement ``entries``, ``evaluate``, ``failures`` and ``body``."""

    claim: ClassVar[Claim]
    #: Whose methods it needs, for the reason it is not evaluated ("a proposed method", ...).
    needs: ClassVar[str]
    #: The method whose failing environments its gallery shows, the tubes the gallery draws and
    #: whether it draws the saturated run too; no tubes: no gallery.
    gallery_method: ClassVar[str] = SUBJECT
    gallery_tubes: ClassVar[tuple[str, ...]] = ()
    gallery_saturated: ClassVar[bool] = False
    #: Further claims.json sections it fills, per entry (``extras``).
    sections: ClassVar[tuple[str, ...]] = ()

    @property
    def key(self) -> str:
        return self.claim.key

    def entries(self, pop: Population) -> list[Entry]:
        raise NotImplementedError

    def worst_entries(self, pop: Population) -> list[Entry]:
        """The entries whose failing environments claims.json lists (by default all of them)."""
        return self.entries(pop)

    def gallery_entry(self) -> str:
        """The ``worst`` entry the gallery shows."""
        return f"{self.key} {self.gallery_method}"

    def unevaluated(self, pop: Population) -> str | None:
        """Why the population cannot evaluate the claim (``None`` when it can)."""
        return None if self.entries(pop) else f"population.methods has no {self.needs}"

    def evaluate(self, pop: Population, entry: Entry) -> dict:
        raise NotImplementedError

    def extras(self, pop: Population, entry: Entry) -> dict[str, Any]:
        """``section -> value`` for each of ``sections``."""
        return {}

    def failures(self, pop: Population, entry: Entry) -> list[tuple[float, str, str]]:
        """``(order, env, why)`` of every environment that breaks the claim; the lowest order is the worst."""
        raise NotImplementedError

    def worst(self, pop: Population, entry: Entry, k: int) -> list[dict]:
        out = sorted(self.failures(pop, entry), key=lambda v: (v[0], v[1]))
        return [{"env": e, "why": why} for _, e, why in out[:k]]

    def heading(self) -> str:
        return f"## {self.key}: {self.claim.text} ({self.claim.source})"

    def section(self, doc: Mapping) -> list[str]:
        """The claim's section of the report: heading, why it is not evaluated (if so), its table."""
        why = (doc.get("not_evaluated") or {}).get(self.key)
        return [self.heading(), "", *([f"Not evaluated: {why}.", ""] if why else []), *self.body(doc)]

    def body(self, doc: Mapping) -> list[str]:
        raise NotImplementedError


class SubjectClaim(PopulationClaim):
    """A claim about each of the population's methods of the subject's kind."""

    needs = "proposed method"

    def entries(self, pop):
        return [Entry(m, m) for m in pop.subjects]


class BaselineClaim(PopulationClaim):
    """A claim about each of the population's methods of the baseline's kind."""

    needs = "Das et al. variant"
    gallery_method = BASELINE
    gallery_tubes = (SUBJECT, BASELINE)

    def entries(self, pop):
        return [Entry(d, d) for d in pop.baselines]


class WithinLimit(SubjectClaim):
    """C1: the subject's tube tracked within ``u_max`` by the unsaturated PPC."""

    claim = WITHIN_LIMIT
    gallery_tubes = (SUBJECT, BASELINE)
    sections = ("C1_by_straight_overlap",)

    def _judged(self, pop, entry):
        ok = pop.feasible(entry.method)
        peaks = ok["peak_over_u_max"].astype(float)
        c1 = self.claim.judge(ok["sim_status"] == "completed", peaks)
        return ok, peaks, c1, pd.Series(c1.holds & c1.determined, index=ok.index)

    def evaluate(self, pop, entry):
        ok, peaks, c1, within = self._judged(pop, entry)
        return pop.share(within[c1.determined], entry.method, peak_max=_g(peaks.max()) if len(peaks) else None,
                         undetermined_tube_exit=int((~c1.determined).sum()),
                         tube_exit=int((ok["sim_status"] == "tube_exit").sum()),
                         **({"funnel_exit": int((ok["sim_status"] == "funnel_exit").sum())} if pop.cascade else {}))

    def extras(self, pop, entry):
        ok, peaks, _, within = self._judged(pop, entry)
        bins = _bins(ok["straight_overlap_m"])
        return {"C1_by_straight_overlap": [
            {"straight_overlap": str(label), "holds": int(within[bins == label].sum()), "of": int((bins == label).sum()),
             "peak_median": _g(peaks[bins == label].median()) if (bins == label).any() else None}
            for label in bins.cat.categories]}

    def failures(self, pop, entry):
        out = []
        for e, r in pop.feasible(entry.method).iterrows():
            peak = float(r["peak_over_u_max"])
            if r["sim_status"] != "completed" or peak > 1.0:
                out.append((-(peak + (10.0 if r["sim_status"] != "completed" else 0.0)), e,
                            f"peak |u|/u_max = {peak:.3f}" + _ended(r["sim_status"])))
        return out

    def body(self, doc):
        L = ["| method | holds | share [95 % CI] | highest peak / u_max | not evaluated |", "|---|---|---|---|---|"]
        L += [f"| {m} | {c['holds']} of {c['of']} | {percent(c)} | {c['peak_max']} | {tally(c['not_evaluated'])} |"
              for m, c in doc[self.key].items()]
        L += ["", "C1 against how deep the straight-line tube (half-width w_min) runs into the obstacles:", "",
              "| method | straight-line overlap | holds | median peak / u_max |", "|---|---|---|---|"]
        for m, bins in doc["C1_by_straight_overlap"].items():
            L += [f"| {m} | {b['straight_overlap']} | {b['holds']} of {b['of']} | {b['peak_median']} |" for b in bins]
        return L


class ExceedsLimit(BaselineClaim):
    """C2: the baseline's tube needs more than ``u_max``."""

    claim = EXCEEDS_LIMIT

    def evaluate(self, pop, entry):
        ok = pop.feasible(entry.method)
        peaks = ok["peak_over_u_max"].astype(float)
        c2 = self.claim.judge(ok["sim_status"] == "completed", peaks)  # undetermined: tallied under its status
        return pop.share(pd.Series(c2.holds, index=ok.index)[c2.determined], entry.method,
                         undetermined_tube_exit=int((~c2.determined).sum()),
                         peak_median=_g(peaks.median()) if len(peaks) else None)

    def failures(self, pop, entry):
        return [(float(r["peak_over_u_max"]), e, f"peak |u|/u_max = {float(r['peak_over_u_max']):.3f}")
                for e, r in pop.feasible(entry.method).iterrows()
                if float(r["peak_over_u_max"]) <= 1.0 and r["sim_status"] == "completed"]

    def body(self, doc):
        L = ["| variant | holds | share [95 % CI] | median peak / u_max | undetermined (left tube first) | not evaluated |",
             "|---|---|---|---|---|---|"]
        return L + [f"| {d} | {c['holds']} of {c['of']} | {percent(c)} | {c['peak_median']} | {c['undetermined_tube_exit']} | "
                    f"{tally(c['not_evaluated'])} |" for d, c in doc[self.key].items()]


class EffortReduction(PopulationClaim):
    """C3: the subject's effort against each baseline's, where both runs completed."""

    claim = EFFORT_REDUCTION
    gallery_tubes = (SUBJECT, BASELINE)

    def entries(self, pop):
        return [Entry(f"{p} vs {d}", p, d) for d in pop.baselines for p in pop.subjects]

    def worst_entries(self, pop):
        return [Entry(f"{p} vs {BASELINE}", p, BASELINE) for p in pop.subjects] if BASELINE in pop.methods else []

    def gallery_entry(self):
        return f"{self.key} {SUBJECT} vs {BASELINE}"

    def unevaluated(self, pop):
        return None if self.entries(pop) else "needs a proposed method and a Das et al. variant in population.methods"

    def evaluate(self, pop, entry):
        red = reduction_table(pop.table, entry.method, entry.baseline)
        doc: dict[str, Any] = {"n": int(len(red)), "environments": pop.environments,
                               "not_compared": pop.environments - int(len(red))}
        if not len(red):
            return doc
        tot = red["reduction_total"]
        doc.update(median=pop.interval(tot, "median"), iqr=[_g(tot.quantile(0.25)), _g(tot.quantile(0.75))],
                   share_total_ge_40=pop.interval((tot >= REDUCTION_TOTAL_MIN).astype(float)),
                   share_each_input_ge_30=pop.interval(_each_input(red, REDUCTION_EACH_MIN).astype(float)),
                   share_claim=pop.interval(reduction_holds(tot, red[_reduction_columns(red)]).astype(float)),
                   share_negative=_g(float((tot < 0).mean())),
                   **{f"median_{u}": _g(red[f"reduction_{u}"].median()) for u in pop.inputs})
        return doc

    def failures(self, pop, entry):
        red = reduction_table(pop.table, entry.method, entry.baseline)
        holds = reduction_holds(red["reduction_total"], red[_reduction_columns(red)])
        inputs = [c.removeprefix("reduction_") for c in _reduction_columns(red)]
        out = []
        for (_, r), ok in zip(red.iterrows(), holds):
            if not ok:
                per = ", ".join(f"{u} {r[f'reduction_{u}']:.0%}" for u in inputs)
                out.append((r["reduction_total"], r["env"], f"reduction {r['reduction_total']:.0%} ({per})"))
        return out

    def body(self, doc):
        L = ["| proposed vs baseline | compared | median reduction [95 % CI] | IQR | share >= 40 % total | "
             "share >= 30 % each input | share meeting both | share negative |", "|---|---|---|---|---|---|---|---|"]
        for key, c in doc[self.key].items():
            if not c["n"]:
                L.append(f"| {key} | 0 of {c['environments']} | n/a | | | | | |")
                continue
            iqr = f"{c['iqr'][0]:.0%} to {c['iqr'][1]:.0%}"
            L.append(f"| {key} | {c['n']} of {c['environments']} | {percent(c['median'])} | {iqr} | "
                     f"{percent(c['share_total_ge_40'])} | {percent(c['share_each_input_ge_30'])} | "
                     f"{percent(c['share_claim'])} | {c['share_negative']:.0%} |")
        return L


class StaysInTube(SubjectClaim):
    """C4 (this project's check): the saturated PPC stays in the subject's tube under bounded disturbances."""

    claim = Claim("C4", "saturated PPC stays in the proposed tube under disturbances |d| <= d_up",
                  "this project's check of the guarantee the tube is synthesized for")
    gallery_tubes = (SUBJECT,)
    gallery_saturated = True

    def evaluate(self, pop, entry):
        ok = pop.feasible(entry.method)
        robust = (ok["sat_status"] == "completed") & (_exits(ok) == 0)
        return pop.share(robust, entry.method,
                         # The config's own disturbance (constant, at the bound) counts with the worst cases.
                         random_only=pop.interval((ok["mc_random_exits"].astype(int) == 0).astype(float)),
                         worst_only=pop.interval(((ok["mc_worst_exits"].astype(int) == 0)
                                                  & (ok["sat_status"] == "completed")).astype(float)),
                         runs_per_tube=int(ok["mc_runs"].astype(int).max()) if len(ok) else 0,
                         **({"funnel_exits": int(ok["mc_funnel_exits"].astype(int).sum()),
                             "saturated_funnel_exit": int((ok["sat_status"] == "funnel_exit").sum())}
                            if pop.cascade else {}))

    def failures(self, pop, entry):
        out = []
        for e, r in pop.feasible(entry.method).iterrows():
            ex = int(r["mc_random_exits"]) + int(r["mc_worst_exits"]) + (r["sat_status"] != "completed")
            if ex:
                funnel = int(r["mc_funnel_exits"]) + (r["sat_status"] == "funnel_exit") if "mc_funnel_exits" in r else 0
                n = int(r["mc_runs"]) + 1
                out.append((-ex, e, f"{ex} of {n} saturated runs left the tube" if not funnel else
                            f"{ex} of {n} runs exit ({ex - funnel} tube, {funnel} funnel)"))
        return out

    def body(self, doc):
        L = ["Random: seeded piecewise-constant disturbances; worst case: the outward disturbance, the "
             f"{_corner_words(doc)} constant corners and the config's own (constant) disturbance.", "",
             "| method | no exit in any run | no exit, random runs | no exit, worst cases | runs per tube | not evaluated |",
             "|---|---|---|---|---|---|"]
        L += [f"| {m} | {c['holds']} of {c['of']}: {percent(c)} | {percent(c['random_only'])} | {percent(c['worst_only'])} | "
              f"{c['runs_per_tube'] + 1} | {tally(c['not_evaluated'])} |" for m, c in doc[self.key].items()]
        funnels = [f"{m}: {c['funnel_exits']} disturbance runs and {c['saturated_funnel_exit']} runs under the config's "
                   "disturbance" for m, c in doc[self.key].items() if "funnel_exits" in c]
        if funnels:
            L += ["", "Exits include funnel exits (a stage's error left its funnel, so the run stopped: the guarantee's "
                  "premise failed), counted on their own: " + "; ".join(funnels) + "."]
        return L


class BaselineCertified(BaselineClaim):
    """C5 (this project's check): the baseline's tube passes the all-t certificate."""

    claim = Claim("C5", "Das et al. tube passes the all-t certificate",
                  "this project's check: the all-t certificate of the baseline's tube")

    def evaluate(self, pop, entry):
        ok = pop.feasible(entry.method)
        failed = [str(f) for f in ok["certificate_failed"]]
        return pop.share(ok["certificate_passed"].map(_b).astype(bool), entry.method,
                         obstacle_failures=int(sum("obstacle:" in f for f in failed)),
                         actuator_failures=int(sum("actuator" in f.split(";") for f in failed)))

    def failures(self, pop, entry):
        out = []
        for e, r in pop.feasible(entry.method).iterrows():
            if not _b(r["certificate_passed"]):
                failed = [f for f in str(r["certificate_failed"]).split(";") if f]
                out.append((-len(failed), e, "failed: " + ", ".join(failed)))
        return out

    def body(self, doc):
        L = ["| variant | holds | share [95 % CI] | meets an obstacle between samples | fails the actuator row | not evaluated |",
             "|---|---|---|---|---|---|"]
        return L + [f"| {d} | {c['holds']} of {c['of']} | {percent(c)} | {c['obstacle_failures']} | "
                    f"{c.get('actuator_failures', 0)} | {tally(c['not_evaluated'])} |" for d, c in doc[self.key].items()]


def _corner_words(doc: Mapping) -> str:
    """The number of constant corners, 2^m, in words for two and three inputs."""
    n = 2 ** len(doc.get("inputs") or ("u1", "u2"))
    return {4: "four", 8: "eight"}.get(n, str(n))


#: The population's claims, in report order.
CLAIM_SET: tuple[PopulationClaim, ...] = (WithinLimit(), ExceedsLimit(), EffortReduction(), StaysInTube(), BaselineCertified())
#: Each claim's statement, and where it comes from: the paper's comparison (C1-C3) or this project's checks (C4, C5).
CLAIMS = {c.key: c.claim.text for c in CLAIM_SET}
SOURCES = {c.key: c.claim.source for c in CLAIM_SET}
#: The claims with a gallery, and the method whose failing environments it shows.
GALLERY = {c.key: c.gallery_method for c in CLAIM_SET if c.gallery_tubes}


def _certified(pop: Population) -> dict:
    """The subject's tubes passing the all-t certificate, and of them proved."""
    out = {}
    for m in pop.subjects:
        ok = pop.feasible(m)
        out[m] = {"holds": int(sum(_b(v) for v in ok["certificate_passed"])), "of": int(len(ok)),
                  "proved": int(sum(_b(v) for v in ok.get("certificate_proved", [])))}
    return out


def claims(table: pd.DataFrame, *, bootstrap_n: int, bootstrap_seed: int,
           claim_set: Sequence[PopulationClaim] = CLAIM_SET) -> dict:
    """Every claim's share (with its interval and tally) from a population summary table."""
    pop = Population(table, bootstrap_n, bootstrap_seed)
    doc: dict[str, Any] = {"format": "stt-population-claims/1", "environments": pop.environments, "methods": pop.methods,
                           "inputs": pop.inputs, "claims": {c.key: c.claim.text for c in claim_set},
                           "sources": {c.key: c.claim.source for c in claim_set},
                           **{c.key: {} for c in claim_set}, **{s: {} for c in claim_set for s in c.sections},
                           "feasible": {m: int(sum(_b(v) for v in pop.rows(m)["feasible"])) for m in pop.methods},
                           CERTIFIED: _certified(pop)}
    for c in claim_set:
        for entry in c.entries(pop):
            doc[c.key][entry.label] = c.evaluate(pop, entry)
            for section, value in c.extras(pop, entry).items():
                doc[section][entry.label] = value
    doc["not_evaluated"] = {c.key: why for c in claim_set if (why := c.unevaluated(pop))}
    return doc


def _claim(key: str, claim_set: Sequence[PopulationClaim] = CLAIM_SET) -> PopulationClaim:
    for c in claim_set:
        if c.key == key:
            return c
    raise ValueError(f"unknown claim {key!r} (expected one of {', '.join(c.key for c in claim_set)})")


def worst_environments(table: pd.DataFrame, claim: str, method: str, *, k: int, das: str = BASELINE) -> list[dict]:
    """The ``k`` environments that break ``claim`` worst for ``method`` (with why), worst first."""
    c = _claim(claim)
    entry = Entry(f"{method} vs {das}", method, das) if isinstance(c, EffortReduction) else Entry(method, method)
    return c.worst(Population(table, 0, 0), entry, k)


def gallery_key(claim: str) -> str:
    """The ``worst`` entry a claim's gallery shows."""
    return _claim(claim).gallery_entry()


def claims_document(summary_csv, *, spec: Mapping[str, Any], claim_set: Sequence[PopulationClaim] = CLAIM_SET) -> dict:
    """claims.json: [`claims`][stt.studies.population.claims.claims] plus the worst environments of every claim and entry."""
    table = pd.read_csv(summary_csv)
    boot = spec.get("bootstrap") or {}
    doc = claims(table, bootstrap_n=int(boot.get("n", 2000)), bootstrap_seed=int(boot.get("seed", 0)), claim_set=claim_set)
    k = int(spec.get("gallery", 6))
    pop = Population(table, 0, 0)
    doc["worst"] = {f"{c.key} {e.label}": c.worst(pop, e, k) for c in claim_set for e in c.worst_entries(pop)}
    doc["population"] = {"name": spec["name"], "seed": int(spec.get("seed", 0)), "size": int(spec["size"])}
    return doc
