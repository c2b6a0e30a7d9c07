"""The paper's comparison claims, each defined once (docs/design.md section 11).

The reproduction report judges them on the paper run, the claim-robustness study on every
Z3 variant of the baseline, and a population on every environment; all three read the
verdicts from here, so a run means the same for a claim wherever it is judged. Every judge
works element-wise on arrays (one run is an array of one).

A claim about a run's effort is decided only by what the run measured: a run that left its
tube before the end says nothing about the effort the whole task needs, so it is
*undetermined*, except where the part that exists already decides the claim (a peak above
``u_max`` before the exit). Undetermined runs are counted under their status, never dropped.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["Claim", "Judgement", "WITHIN_LIMIT", "EXCEEDS_LIMIT", "EFFORT_REDUCTION", "PAPER_CLAIMS", "within_limit",
           "exceeds_limit", "reduction", "reduction_holds", "reduced_effort", "REDUCTION_TOTAL_MIN", "REDUCTION_EACH_MIN", "BASELINE_COLUMNS",
           "SUBJECT_COLUMNS", "BOTH_HOLD_COLUMN"]

#: "reduced by about 50 %" read as at least 40 % in total and 30 % on each input (docs/design.md section 2).
REDUCTION_TOTAL_MIN = 0.40
REDUCTION_EACH_MIN = 0.30

# The claim-robustness table (``claim_robustness.csv``) and its summary are a published format
# (README, docs/design.md section 3): their columns keep the names they had when only the
# paper's pair was compared, whichever methods the comparison names, so readers of the files
# need no change. These two constants are the only place those names are spelt.
BASELINE_COLUMNS = "das"
"""Prefix of the baseline's columns: ``<prefix>_status``, ``<prefix>_u<i>_peak``, ``<prefix>_u<i>_sum_sq``."""
SUBJECT_COLUMNS = "proposed"
"""The summary's key of the subject's figures, and the first word of ``BOTH_HOLD_COLUMN``."""
BOTH_HOLD_COLUMN = f"{SUBJECT_COLUMNS}_under_{BASELINE_COLUMNS}_over"
"""The column (and summary key) "subject within u_max while the baseline exceeds it"."""


@dataclass(frozen=True)
class Claim:
    """A claim: its key in the reports, what it says, where it comes from and, for a claim
    judged per run, its element-wise judge (``judge(...) -> Judgement``)."""

    key: str
    text: str
    source: str
    judge: Callable[..., "Judgement"] | None = None


@dataclass(frozen=True)
class Judgement:
    """Element-wise verdicts: ``holds`` where ``determined``; elsewhere the run did not decide it."""

    holds: np.ndarray
    determined: np.ndarray

    def verdict(self, i: int = 0) -> bool | None:
        """One run's verdict: ``True``, ``False`` or ``None`` (undetermined)."""
        return bool(self.holds[i]) if bool(self.determined[i]) else None




def _arrays(completed, peak_ratio) -> tuple[np.ndarray, np.ndarray]:
    """Flags and peak ratios as arrays; a missing peak (``None``, a run with no sample) is NaN."""
    return np.atleast_1d(np.asarray(completed, dtype=bool)), np.atleast_1d(np.asarray(peak_ratio, dtype=float))


def within_limit(completed, peak_ratio) -> Judgement:
    """C1 per run: the peak ``max_i |u_i| / u_max,i`` is at most 1. A run that did not complete
    decides it only when its peak is already above 1 (then it does not hold)."""
    completed, peak = _arrays(completed, peak_ratio)
    return Judgement(peak <= 1.0, completed | (peak > 1.0))  # no peak (NaN) decides nothing


def exceeds_limit(completed, peak_ratio) -> Judgement:
    """C2 per run: the peak is above 1 on some axis. A run that did not complete decides it
    only when its peak is already above 1 (then it holds)."""
    completed, peak = _arrays(completed, peak_ratio)
    holds = peak > 1.0
    return Judgement(holds, completed | holds)


def reduction(ours, base) -> tuple[np.ndarray, np.ndarray]:
    """``1 - ours / base`` of ``sum_k u_i^2``: in total and per input (arrays ``(..., m)``)."""
    ours, base = np.asarray(ours, dtype=float), np.asarray(base, dtype=float)
    return 1.0 - ours.sum(axis=-1) / base.sum(axis=-1), 1.0 - ours / base


def reduction_holds(total, each) -> np.ndarray:
    """C3 on reductions of two completed runs: ``total >= 40 %`` and every input's ``>= 30 %``."""
    return (np.asarray(total) >= REDUCTION_TOTAL_MIN) & (np.asarray(each) >= REDUCTION_EACH_MIN).all(axis=-1)


def reduced_effort(completed, total, each) -> Judgement:
    """C3 per pair of runs: ``completed`` (both runs completed) decides it, then
    [`reduction_holds`][stt.analysis.claims.reduction_holds] on their reductions."""
    completed = np.atleast_1d(np.asarray(completed, dtype=bool))
    return Judgement(np.atleast_1d(reduction_holds(total, each)) & completed, completed)


WITHIN_LIMIT = Claim("C1", "proposed tube within u_max for the whole run (unsaturated PPC)", "the paper, Section Comparison",
                     within_limit)
EXCEEDS_LIMIT = Claim("C2", "Das et al. tube exceeds u_max (unsaturated PPC)", "the paper, Section Comparison",
                      exceeds_limit)
EFFORT_REDUCTION = Claim("C3", f"effort reduction >= {100 * REDUCTION_TOTAL_MIN:.0f} % total and >= "
                         f"{100 * REDUCTION_EACH_MIN:.0f} % on each input", "the paper, Section Comparison and abstract",
                         reduced_effort)
PAPER_CLAIMS = (WITHIN_LIMIT, EXCEEDS_LIMIT, EFFORT_REDUCTION)
