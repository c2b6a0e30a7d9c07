"""The population report (``population.md``) and its figures, from the summary and claims files only.

Each claim writes its own section ([`PopulationClaim.section`][stt.studies.population.claims.PopulationClaim.section])
and names its gallery; this module frames them: the population and its feasibility first,
the claims in ``CLAIM_SET`` order, the subject's certified tubes, the worst environments of
every claim (with the ids that rerun them) and the figures.
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Sequence

import pandas as pd

from ...io.atomic import atomic_write_text
from .claims import CERTIFIED, CLAIM_SET, PopulationClaim, reduction_table
from .plots import gallery, peak_histograms, reduction_cdf
from .study import DAS_METHODS, PROPOSED_METHODS

__all__ = ["report_markdown", "write_report"]


def _evaluated(doc: Mapping, key: str) -> int:
    """In how many environments the claim of a ``worst`` entry (``"C1 proposed"``, ``"C3 p vs d"``) was evaluated."""
    claim, method = key.split(" ", 1)
    entry = doc.get(claim, {}).get(method) or {}
    return int(entry.get("n" if claim == "C3" else "of", 0))


def _introduction(doc: Mapping, *, name: str, seed: int, envs_dir: str) -> list[str]:
    n = doc["environments"]
    L = [f"# Population `{name}`: the paper's claims over {n} environments", "",
         f"Environments drawn by `stt.studies.population.environments` from seed {seed} (environment `eNNNN` from the seed pair "
         f"`[{seed}, NNNN]`); every one is an ordinary config in `{envs_dir}/<env>/config.yaml` and reruns alone "
         "with `snakemake -j2 --configfile <that file>`. Shares are of the environments where the claim could be "
         "evaluated (n); the rest are tallied by status. Brackets: bootstrap 95 % intervals. "
         "Method: docs/design.md section 11.", "",
         "## Feasibility", "", "| method | feasible | of |", "|---|---|---|"]
    return L + [f"| {m} | {v} | {n} |" for m, v in doc["feasible"].items()]


def _worst_cases(doc: Mapping, worst: Mapping[str, Sequence[Mapping]]) -> list[str]:
    L = ["## Worst cases (rerun with the environment's config)", ""]
    for key, items in worst.items():
        if items:
            L.append(f"- **{key}**: " + "; ".join(f"`{w['env']}` ({w['why']})" for w in items))
        else:
            L.append(f"- **{key}**: " + ("no environment breaks it" if _evaluated(doc, key) else
                                         "not evaluated in any environment (its tally above says why)"))
    return L


def report_markdown(doc: Mapping, *, name: str, seed: int, worst: Mapping[str, Sequence[Mapping]], figures: Sequence[str],
                    envs_dir: str, claim_set: Sequence[PopulationClaim] = CLAIM_SET) -> str:
    """The population report: every claim's share, interval and tally, the worst cases with seeds."""
    L = _introduction(doc, name=name, seed=seed, envs_dir=envs_dir)
    for claim in claim_set:
        L += ["", *claim.section(doc)]
    L += ["", "Proposed tubes passing the all-t certificate (of them proved, i.e. every condition in a sufficient "
          "reading: only the sound actuator row is; docs/design.md section 15): "
          + ", ".join(f"{m} {c['holds']} of {c['of']} ({c.get('proved', 0)} proved)"
                      for m, c in doc[CERTIFIED].items()) + ".", ""]
    L += _worst_cases(doc, worst)
    L += ["", "## Figures", ""] + [f"- `{f}`" for f in figures] + [""]
    return "\n".join(L)


def _overview_figures(table: pd.DataFrame, doc: Mapping, name: str, outputs: Mapping[str, str]) -> list[str]:
    """The reduction CDF and the peak histograms."""
    methods = set(table["method"])
    reductions = {p: {d: reduction_table(table, p, d)["reduction_total"].tolist() for d in DAS_METHODS if d in methods}
                  for p in PROPOSED_METHODS if p in methods}
    reduction_cdf(reductions, out_png=outputs["cdf_png"], out_pdf=outputs["cdf_pdf"],
                  title=f"population {name}: effort reduction against the Das et al. variants ({doc['environments']} environments)")
    peak_histograms(table, out_png=outputs["hist_png"], out_pdf=outputs["hist_pdf"],
                    title=f"population {name}: peak |u| / u_max of the unsaturated PPC")
    return [outputs["cdf_png"], outputs["hist_png"]]


def write_report(summary_csv, claims_json, *, spec: Mapping[str, Any], envs_dir, outputs: Mapping[str, str],
                 claim_set: Sequence[PopulationClaim] = CLAIM_SET) -> None:
    """Figures (``outputs``: ``cdf_png``/``cdf_pdf``, ``hist_png``/``hist_pdf``, ``gallery_<C>_png``/``_pdf``)
    and the markdown report (``outputs["report"]``), from the summary and claims files only."""
    table = pd.read_csv(summary_csv)
    with open(claims_json) as f:
        doc = json.load(f)
    name = spec["name"]
    figures = _overview_figures(table, doc, name, outputs)
    for claim in (c for c in claim_set if c.gallery_tubes):
        key = claim.gallery_entry()
        png, pdf = outputs[f"gallery_{claim.key}_png"], outputs[f"gallery_{claim.key}_pdf"]
        gallery(claim.key, doc["worst"].get(key, []), tubes=claim.gallery_tubes, saturated=claim.gallery_saturated,
                envs_dir=envs_dir, out_png=png, out_pdf=pdf, description=f"{claim.claim.text} ({key})")
        figures.append(png)
    report = outputs["report"]
    rel = [os.path.relpath(f, os.path.dirname(report)) for f in figures]
    atomic_write_text(report, report_markdown(doc, name=name, seed=int(spec.get("seed", 0)), worst=doc["worst"],
                                              figures=rel, envs_dir=str(envs_dir), claim_set=claim_set))
