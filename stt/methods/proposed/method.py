"""The paper's actuator-aware method (eq. ``stts_opt``) as a [`TubeMethod`][stt.methods.TubeMethod].

Options: [`stt.methods.options.ProposedOptions`][stt.methods.options.ProposedOptions] (``synthesis.proposed``). The synthesis
([`stt.methods.proposed.driver`][stt.methods.proposed.driver], CasADi + IPOPT) is imported only when a tube is synthesized. The
certificate checks the width bound ``w_min`` of eq. ``stt_opt_tube_width_constr`` and the
actuator condition with the ``alpha_mode`` the tube was synthesized with.

For an N-th order cascade (``controller.stages``) the NLP also imposes the conditions of
stages 2..N ([`stt.tracking.stage_bounds.stage_rows`][stt.tracking.stage_bounds.stage_rows], [`stt.methods.proposed.stages`][stt.methods.proposed.stages]); funnel
parameters that leave no room for any tube are a [`SynthesisError`][stt.core.errors.SynthesisError]
naming the stage's group (``stage:<i>``).
"""

from __future__ import annotations

from ...core.actuator import SOUND_KEYS
from ...core.errors import SynthesisError
from ...tracking.stage_bounds import STAGE_KEYS, StageInfeasible, stage_rows
from ..options import ProposedOptions, check_sample_times
from ..registry import MethodResult, Variant
from .diagnosis import diagnose, explain

__all__ = ["METHOD", "ProposedMethod"]


class ProposedMethod:
    name = "proposed"
    options_type = ProposedOptions
    reads = ("task", "system", "controller.u_max", "synthesis.proposed")
    #: Read besides for an N-th order cascade: the rows of stages 2..N.
    cascade_reads = STAGE_KEYS
    #: The ``kind`` of the tubes it makes (``stt-tube/1``), checked against a tube file's ``method`` block.
    tube_kind = "bernstein"
    section_schema = None
    #: Display label and colour (Okabe-Ito), read by every figure and the leaderboard.
    label = "Proposed"
    colour = "#0072B2"
    #: Its role in the paper's comparison (``stt.methods.ROLES``): the tube whose claims C1 and
    #: C4 are judged, tracked also by the saturated PPC and under disturbances.
    role = "subject"
    #: How a report's sentences name it, and its column in the paper's published effort table.
    prose_name = "proposed"
    published_key = "proposed"
    #: Its column header in the paper's Table (LaTeX).
    tex_label = "Proposed"
    #: A study's ``proposed`` is the paper's reading, whatever the base config's ``alpha_mode``.
    study_overrides = {"alpha_mode": "paper"}
    #: Runs named ``proposed-<variant>`` (the workflow's and the populations'); those with
    #: overrides are tubes of their own in a population (docs/design.md sections 11 and 15).
    variants = {
        "saturated": Variant("Proposed (saturated)", "#009E73"),
        "conservative": Variant("Proposed, conservative alpha", "#56B4E9", {"alpha_mode": "conservative"}),
        "sound": Variant("Proposed, sufficient row", "#CC79A7", {"alpha_mode": "sound"}),
        "sound-saturated": Variant("Sufficient (saturated)", "#CC79A7"),
    }

    def reads_for(self, config) -> tuple[str, ...]:
        """The keys the synthesis reads for ``config``: ``reads``, the cascade's rows for an
        N-th order model, and the sound actuator reading's inputs (``stt.core.actuator.SOUND_KEYS``)
        for ``alpha_mode: sound``."""
        keys = self.reads + (self.cascade_reads if (config.get("controller") or {}).get("stages") else ())
        if ((config.get("synthesis") or {}).get("proposed") or {}).get("alpha_mode") == "sound":
            keys += SOUND_KEYS
        return keys

    def structure(self, scenario) -> tuple:
        """The structure of the NLP the scenario's synthesis builds (the solver cache's key): a sweep's
        points of one structure share one built solver (``stt.studies.sweep.run``)."""
        from .driver import ProposedSynthesizer

        return tuple(ProposedSynthesizer.structure_of(scenario.task, scenario.options_for(self.name)).values())

    def diagnose(self, scenario) -> list[str]:
        """Why the synthesis finds no tube for ``scenario``, in its terms
        ([`stt.methods.proposed.diagnosis`][stt.methods.proposed.diagnosis]: necessary conditions of its NLP)."""
        options = scenario.options_for(self.name)
        try:
            condition = scenario.actuator_condition(options.alpha_mode, w_min=options.w_min)
        except ValueError as exc:
            return [f"the actuator row cannot be formed: {exc}"]
        return explain(diagnose(scenario.task, options, condition), options)

    def check(self, options: ProposedOptions, task) -> None:
        check_sample_times(options.sample_dt, task.t_c, where="synthesis.proposed")
        for name, box in (("target_set", task.target), ("start_set", task.start)):
            if any(2 * options.w_min > hi - lo + 1e-9 for lo, hi in zip(box.lower, box.upper)):
                raise ValueError(f"synthesis.proposed.w_min: a tube of half-width {options.w_min} cannot fit in task.{name}")

    def certificate_reading(self, options: ProposedOptions) -> dict:
        return {"w_min": options.w_min, "alpha_mode": options.alpha_mode}

    def synthesize(self, scenario) -> MethodResult:
        from .driver import synthesize_proposed

        options = scenario.options_for(self.name)
        actuator = scenario.actuator_condition(options.alpha_mode, w_min=options.w_min)
        result = synthesize_proposed(scenario.task, scenario.require("bounds"), options, u_max=scenario.require("u_max"),
                                     stages=_stage_rows(scenario, options.alpha_mode), actuator=actuator)
        stats = dict(result.stats, actuator=actuator.assumptions) if actuator.sufficient else result.stats
        return MethodResult(tube=result.tube, stats=stats)


def _stage_rows(scenario, alpha_mode: str):
    """The rows of stages 2..N for a cascade's scenario, else ``None``."""
    if scenario.stage_limits is None:
        return None

    try:
        hold = float(scenario.config["simulation"]["control_period"]) if alpha_mode == "sound" else 0.0
        return stage_rows(scenario.controller_for(saturated=True), scenario.stage_limits, alpha_mode=alpha_mode,
                          hold_s=hold)
    except StageInfeasible as exc:
        raise SynthesisError(f"proposed synthesis: no tube can satisfy stage:{exc.stage} ({exc})",
                             status="stage_infeasible", violated=(f"stage:{exc.stage}",)) from None


METHOD = ProposedMethod()
