# Config validation and the config subsets each rule depends on.
#
# Config reaches scripts only through params:, and each rule gets only the sections
# it reads, so a changed gain reruns simulation and what follows, not synthesis.
from stt import methods
from stt.config.validate import ConfigError, validate_config
from stt.config.overrides import apply, canonical, subset
from stt.config.scenario import CASCADE_KEYS, CERTIFICATE_KEYS, SIMULATION_KEYS, SOUND_KEYS

try:
    config = validate_config(config, source="config (config/config.yaml and overrides)")
except ConfigError as exc:
    raise WorkflowError(f"invalid config, no job was run: {exc}") from None

RUN = config["run"]
RESULTS = f"results/{RUN}"
FIGURES = "paper_figures" if RUN == "paper" else f"paper_figures/{RUN}"
METHODS = list(config["methods"])
# Who is compared with whom (config section `comparison`, else the methods' roles; stt.methods.comparison).
# The subject must be built by this run (its log is compared); a baseline need not be: the
# claim-robustness study synthesizes its own variants of it (`methods: [proposed]` still runs it).
COMPARISON = methods.comparison(config)
if not COMPARISON.baselines:
    COMPARISON = methods.Comparison(COMPARISON.subject, methods.comparison(config, methods=methods.names()).baselines)
# The subject's tube gets the saturated run, the sufficient variant, the animation; None when
# the run builds no subject (`methods: [das]`).
SUBJECT = COMPARISON.subject if COMPARISON.subject in METHODS else None
# The robustness study's tubes are the registry's subject's, whose actuator row has the alpha
# modes the study compares (stt.studies.robustness).
STUDIED = methods.default_comparison().subject
# The paper's published tube is planar: its replay runs only for a task with two outputs.
PLANAR = len(config["task"]["y0"]) == 2
# A task with a moving obstacle (docs/design.md section 18).
MOVING = any(key in o for o in config["task"].get("obstacles") or [] for key in ("velocity", "translation", "waypoints"))
# An N-th order cascade: its stage conditions read the controller's gains and funnels too.
CASCADE = bool(config["controller"].get("stages"))
# The actuator's limits, which the logged inputs are judged against: controller.u_max for a
# first-order model, the last stage's for a cascade, whose controller.u_max is the virtual
# control's (docs/design.md section 13).
ACTUATOR_U_MAX = (config["controller"].get("stages") or [config["controller"]])[-1]["u_max"]


# The sufficient tube (alpha_mode sound, docs/design.md section 15) beside the paper's
# reading: its certificate, its logs, Fig. 1 and reproduction.md; `sufficient_tube: false`
# leaves it out (it is derived for first-order models only).
SOUND = methods.declared(SUBJECT, "variants", {}).get("sound") if SUBJECT else None
SUFFICIENT = SOUND is not None and config.get("sufficient_tube", True) and not CASCADE
#: Tube variants of a registered method: name -> (method, {dotted key: value}).
VARIANTS = ({f"{SUBJECT}-sound": (SUBJECT, {f"synthesis.{SUBJECT}.{k}": v for k, v in SOUND.overrides.items()})}
            if SUFFICIENT else {})


wildcard_constraints:
    method="|".join(METHODS + list(VARIANTS)),


def sections(*names):
    """The named top-level config sections (a plain dict for params:)."""
    return subset(config, names)


def base_method(name):
    """The registered method behind a tube name (a variant's, or the name itself)."""
    return VARIANTS.get(name, (name, {}))[0]


def synthesis_params(method):
    """What the method reads (its `reads`, from the registry stt.methods; for a cascade also its
    `cascade_reads`), with a variant's overrides."""
    base, changes = VARIANTS.get(method, (method, {}))
    impl = methods.get(base)
    full = apply(config, changes)
    reads = impl.reads_for(full) if hasattr(impl, "reads_for") else impl.reads
    return subset(full, tuple(reads))


def certificate_params(method):
    """The certificate's inputs besides the tube (whose `method` block gives w_min and alpha_mode);
    a sound tube's also the inputs of its actuator reading."""
    base, changes = VARIANTS.get(method, (method, {}))
    sound = apply(config, changes)["synthesis"].get(base, {}).get("alpha_mode") == "sound"
    return subset(config, CERTIFICATE_KEYS + (CASCADE_KEYS if CASCADE else ()) + (SOUND_KEYS if sound else ()))


def simulation_params():
    """What a simulation reads: the task, the system model (not its bounds), the controller."""
    return subset(config, SIMULATION_KEYS)


def unsaturated_logs():
    return {m: f"{RESULTS}/logs/{m}.mcap" for m in METHODS}


def all_logs():
    logs = unsaturated_logs()
    if SUBJECT:
        logs[f"{SUBJECT}-saturated"] = f"{RESULTS}/logs/{SUBJECT}-saturated.mcap"
    for name in VARIANTS:
        logs[name] = f"{RESULTS}/logs/{name}.mcap"
        logs[f"{name}-saturated"] = f"{RESULTS}/logs/{name}-saturated.mcap"
    return logs


def tube_names():
    """Every tube the run builds: its methods' and their variants'."""
    return METHODS + list(VARIANTS)


def paper_artifacts():
    out = [f"{RESULTS}/effort.csv", f"{RESULTS}/effort_limit.json"] + ([f"{RESULTS}/replay.csv"] if PLANAR else [])
    out += expand(f"{RESULTS}/certificates/{{method}}.json", method=tube_names())
    out += list(all_logs().values())
    out += [f"{RESULTS}/logs/foxglove_layout.json"]
    out += expand(f"{FIGURES}/{{name}}.{{ext}}", name=["fig1", "fig2"], ext=["pdf", "png"])
    out += [f"{FIGURES}/table.tex", f"{FIGURES}/reproduction.md"]
    out += animation_artifacts()
    out += robustness_artifacts()
    out += claim_robustness_artifacts()
    return out


def animation_artifacts():
    """The GIF of the subject's run, for the paper run and for a planar task with a moving
    obstacle (`stt animate` draws one of any planar log; rendering takes seconds, so other
    runs make it on request: `snakemake paper_figures/<run>/animation.gif`)."""
    return [f"{FIGURES}/animation.gif"] if PLANAR and SUBJECT and (MOVING or RUN == "paper") else []


def robustness_artifacts():
    """The robustness study synthesizes and tracks the studied method's tubes (any number of
    outputs: 2^m constant corners): empty when `methods` does not have it; reproduction.md says
    it was skipped."""
    if STUDIED not in METHODS:
        return []
    return [f"{RESULTS}/robustness.csv", f"{RESULTS}/robustness_runs.csv"]


def claim_robustness_artifacts():
    """The claim-robustness study of the paper run (workflow/rules/sweep.smk): it needs the
    comparison's subject's log and a baseline, so it is empty when the run builds no subject
    (`methods: [das]`) or no baseline; its table has columns for every input of the task."""
    if not COMPARISON.complete:
        return []
    return [f"{RESULTS}/claim_robustness.csv", f"{RESULTS}/claim_robustness_summary.json"]


def sweep_artifacts():
    """What `rule all` builds for a sweep (config section `sweep`; SWEEP and SWEEP_DIR are
    set by workflow/rules/sweep.smk)."""
    out = [f"{SWEEP_DIR}/{name}" for name in ("summary.csv", "timings.csv", "summary.png", "summary.pdf")]
    if SWEEP.frontier is not None:
        out.append(f"{SWEEP_DIR}/frontier.json")
    return out


def population_report_outputs():
    """The population report's files by name (POP_FIGURES is set by workflow/rules/population.smk)."""
    out = {"report": f"{POP_FIGURES}/population.md"}
    for key, stem in (("cdf", "reduction_cdf"), ("hist", "peak_hist")):
        out.update({f"{key}_png": f"{POP_FIGURES}/{stem}.png", f"{key}_pdf": f"{POP_FIGURES}/{stem}.pdf"})
    for claim in POPULATION_GALLERY:
        out.update({f"gallery_{claim}_png": f"{POP_FIGURES}/gallery_{claim}.png",
                    f"gallery_{claim}_pdf": f"{POP_FIGURES}/gallery_{claim}.pdf"})
    return out


def leaderboard_outputs():
    """The leaderboard's files by name (stt.studies.leaderboard.run; POP_DIR and POP_FIGURES as above)."""
    return {"csv": f"{POP_DIR}/leaderboard.csv", "timings": f"{POP_DIR}/leaderboard_timings.csv",
            "json": f"{POP_DIR}/leaderboard.json", "md": f"{POP_FIGURES}/leaderboard.md",
            "png": f"{POP_FIGURES}/leaderboard.png", "pdf": f"{POP_FIGURES}/leaderboard.pdf"}


def population_artifacts():
    """What `rule all` builds for a population (config section `population`), the leaderboard
    when the population builds one (`population.leaderboard`, or a controller method listed)."""
    return [f"{POP_DIR}/{name}" for name in ("summary.csv", "timings.csv", "claims.json")] + list(
        population_report_outputs().values()
    ) + (list(leaderboard_outputs().values()) if POP.builds_leaderboard else []) + [m for m, _ in POP_STALE]
