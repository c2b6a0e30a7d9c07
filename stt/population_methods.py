"""The method variants a population runs (docs/design.md section 11): each a registered
method with overrides of its ``synthesis.<kind>`` section, and the check that a drawn
environment can serve every variant asked for."""

from __future__ import annotations

import copy
from typing import Any, Mapping, Sequence

from . import methods
from .config import ConfigError
from .task import task_from_config

__all__ = ["METHODS", "PROPOSED_METHODS", "DAS_METHODS", "method_config", "check_variants"]

_AUTHORS = {"degree": 5, "eta_min": 0.42, "eta_max": 0.45, "obstacle_test": "diagonal", "time_basis": "seconds"}

#: name -> (synthesis kind, overrides of ``synthesis.<kind>``).
METHODS: dict[str, tuple[str, dict]] = {
    "proposed": ("proposed", {"alpha_mode": "paper"}),
    "proposed-conservative": ("proposed", {"alpha_mode": "conservative"}),
    "proposed-sound": ("proposed", {"alpha_mode": "sound"}),
    "das": ("das", {}),
    "das-authors-0.35": ("das", {**_AUTHORS, "sample_dt": 0.35}),
    "das-authors-0.6": ("das", {**_AUTHORS, "sample_dt": 0.6}),
    "das-authors-deg7": ("das", {**_AUTHORS, "degree": 7, "sample_dt": 0.6}),
}
PROPOSED_METHODS = tuple(m for m, (k, _) in METHODS.items() if k == "proposed")
DAS_METHODS = tuple(m for m, (k, _) in METHODS.items() if k == "das")


def method_config(cfg: Mapping[str, Any], method: str) -> dict:
    """The environment's config with ``method``'s overrides of ``synthesis.<kind>`` applied."""
    if method not in METHODS:
        raise ValueError(f"population.methods: unknown method {method!r} (expected one of {', '.join(METHODS)})")
    kind, over = METHODS[method]
    out = copy.deepcopy(dict(cfg))
    out["synthesis"][kind].update(copy.deepcopy(over))
    return out


def check_variants(cfg: Mapping[str, Any], names: Sequence[str], *, where: str) -> None:
    """Refuse an environment in which one of the methods ``names`` cannot run (its options
    against the environment's task, e.g. a sample step longer than a drawn ``t_c``): the
    method's own check (:meth:`stt.methods.TubeMethod.check`), as validating the variant's
    config would do, without building the whole scenario again."""
    task = task_from_config(cfg)
    for name in names:
        kind = METHODS[name][0]
        impl = methods.get(kind)
        try:
            impl.check(impl.options_type.from_section(method_config(cfg, name)["synthesis"][kind]), task)
        except ValueError as exc:
            raise ConfigError(f"{where}, method {name}: {exc}") from None
