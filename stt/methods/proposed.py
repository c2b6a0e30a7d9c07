"""The paper's actuator-aware method (eq. ``stts_opt``) as a :class:`~stt.methods.TubeMethod`.

Options: :class:`stt.options.ProposedOptions` (``synthesis.proposed``). The synthesis
(:mod:`stt.synthesis`, CasADi + IPOPT) is imported only when a tube is synthesized. The
certificate checks the width bound ``w_min`` of eq. ``stt_opt_tube_width_constr`` and the
actuator condition with the ``alpha_mode`` the tube was synthesized with.
"""

from __future__ import annotations

from ..options import ProposedOptions
from .registry import MethodResult

__all__ = ["METHOD", "ProposedMethod"]


class ProposedMethod:
    name = "proposed"
    options_type = ProposedOptions
    reads = ("task", "system", "controller.u_max", "synthesis.proposed")
    section_schema = None

    def check(self, options: ProposedOptions, task) -> None:
        if options.sample_dt > task.t_c:
            raise ValueError(f"synthesis.proposed.sample_dt: {options.sample_dt} exceeds task.t_c = {task.t_c}")
        for name, box in (("target_set", task.target), ("start_set", task.start)):
            if any(2 * options.w_min > hi - lo + 1e-9 for lo, hi in zip(box.lower, box.upper)):
                raise ValueError(f"synthesis.proposed.w_min: a tube of half-width {options.w_min} cannot fit in task.{name}")

    def certificate_reading(self, options: ProposedOptions) -> dict:
        return {"w_min": options.w_min, "alpha_mode": options.alpha_mode}

    def synthesize(self, scenario) -> MethodResult:
        from ..synthesis import synthesize_proposed

        result = synthesize_proposed(scenario.task, scenario.require("bounds"), scenario.options_for(self.name),
                                     u_max=scenario.require("u_max"))
        return MethodResult(tube=result.tube, stats=result.stats)


METHOD = ProposedMethod()
