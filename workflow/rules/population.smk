# Populations of environments (config/populations/*.yaml; stt.studies.population.environments, stt.studies.population.study,
# stt.studies.population.claims, stt.studies.population.plots; docs/design.md section 11).
#
#   snakemake -j2 --configfile config/populations/paper.yaml
#
# With a `population` section, `rule all` (Snakefile) targets results/populations/<name>/
# {summary.csv,timings.csv,claims.json} and paper_figures/<name>/ (report and figures).
# Environments run in batches: one job per `batch_size` environments, one process. Each
# batch job writes per-environment files (envs/<env>/{config.yaml,tubes,certificates,logs})
# beside its declared outputs, the batch CSVs (as sweep_batch does) and the manifest of
# those files (stt.io.manifest): a batch whose per-environment file was deleted or changed is
# rerun (it becomes a target when the workflow is parsed, with a note naming the file), and
# population_summary checks that every per-environment file exists. Summary and report are
# local rules.
import sys
from pathlib import Path

if "population" in config:
    # Here, not at the top: these modules reach pandas, which a paper run's parse does without.
    from stt.io.manifest import stale_jobs
    from stt.studies.population.environments import batches as population_batches
    from stt.studies.population.environments import expand_population
    from stt.studies.population.claims import GALLERY as POPULATION_GALLERY
    from stt.studies.population.methods import METHODS as POPULATION_METHODS
    from stt.studies.population.methods import is_controller

    try:
        POP, POP_ENVS = expand_population(config, default_methods=tuple(POPULATION_METHODS))
    except ConfigError as exc:
        raise WorkflowError(f"invalid population, no job was run: {exc}") from None
    POP_DIR = f"results/populations/{POP.name}"
    POP_FIGURES = f"paper_figures/{POP.name}"
    POP_BATCHES = population_batches(POP_ENVS, POP.batch_size)
    POP_BATCH_IDS = [f"{i:03d}" for i in range(len(POP_BATCHES))]
    POP_SPEC = canonical(config["population"])
    POP_TUBE_METHODS = [m for m in POP.methods if not is_controller(m)]
    # The batches see the tube methods only, so adding a controller method (or the
    # leaderboard) reruns the leaderboard, never the batches.
    POP_BATCH_SPEC = canonical({**{k: v for k, v in config["population"].items() if k != "leaderboard"},
                                **({"methods": POP_TUBE_METHODS} if "methods" in config["population"] else {})})

    # Batches whose per-environment files changed since they were written (stt.io.manifest):
    # their manifests become targets of `rule all` (population_artifacts), so they rerun.
    POP_STALE = stale_jobs((f"{POP_DIR}/batches/{b}.csv", f"{POP_DIR}/batches/{b}.files.json") for b in POP_BATCH_IDS)
    for _manifest, _why in POP_STALE:
        print(f"population {POP.name}: batch {Path(_manifest).name.split('.')[0]} reruns: {_why}", file=sys.stderr)

    localrules:
        population_summary,
        population_report,
        leaderboard,

    rule population_batch:
        """`batch_size` environments in one process: every method's synthesis, all-t certificate,
        unsaturated and saturated PPC (MCAP logs) and disturbance runs; infeasible runs are rows."""
        output:
            csv=f"{POP_DIR}/batches/{{batch}}.csv",
            timings=f"{POP_DIR}/batches/{{batch}}.timings.csv",
            manifest=f"{POP_DIR}/batches/{{batch}}.files.json",
        params:
            envs=lambda wc: [e.to_params() for e in POP_BATCHES[int(wc.batch)]],
            spec=POP_BATCH_SPEC,
            methods=POP_TUBE_METHODS,
            envs_dir=f"{POP_DIR}/envs",
        wildcard_constraints:
            batch=r"\d+",
        conda:
            "../envs/stt.yaml"
        log:
            f"{POP_DIR}/jobs/batch-{{batch}}.log",
        script:
            "../scripts/population_batch.py"

    rule population_summary:
        """summary.csv (environment order, deterministic), timings.csv and claims.json."""
        input:
            csv=expand(f"{POP_DIR}/batches/{{batch}}.csv", batch=POP_BATCH_IDS),
            timings=expand(f"{POP_DIR}/batches/{{batch}}.timings.csv", batch=POP_BATCH_IDS),
            manifests=expand(f"{POP_DIR}/batches/{{batch}}.files.json", batch=POP_BATCH_IDS),
        output:
            summary=f"{POP_DIR}/summary.csv",
            timings=f"{POP_DIR}/timings.csv",
            claims=f"{POP_DIR}/claims.json",
        params:
            spec=POP_SPEC,
            envs_dir=f"{POP_DIR}/envs",
        conda:
            "../envs/stt.yaml"
        log:
            f"{POP_DIR}/jobs/summary.log",
        script:
            "../scripts/population_summary.py"

    rule population_report:
        """The reduction CDF, peak histograms, one gallery per claim and the markdown report."""
        input:
            summary=f"{POP_DIR}/summary.csv",
            claims=f"{POP_DIR}/claims.json",
        output:
            **population_report_outputs(),
        params:
            spec=POP_SPEC,
            envs_dir=f"{POP_DIR}/envs",
        conda:
            "../envs/stt.yaml"
        log:
            f"{POP_DIR}/jobs/report.log",
        script:
            "../scripts/population_report.py"

    rule leaderboard_batch:
        """Every method of the population (tube methods from the batch's tubes, controller
        methods online) on the same disturbance set, judged at every RK4 step (stt.studies.leaderboard.run)."""
        input:
            csv=f"{POP_DIR}/batches/{{batch}}.csv",
            timings=f"{POP_DIR}/batches/{{batch}}.timings.csv",
        output:
            csv=f"{POP_DIR}/leaderboard/{{batch}}.csv",
            timings=f"{POP_DIR}/leaderboard/{{batch}}.timings.csv",
        params:
            envs=lambda wc: [e.to_params() for e in POP_BATCHES[int(wc.batch)]],
            spec=POP_SPEC,
            methods=list(POP.methods),
            envs_dir=f"{POP_DIR}/envs",
        wildcard_constraints:
            batch=r"\d+",
        conda:
            "../envs/stt.yaml"
        log:
            f"{POP_DIR}/jobs/leaderboard-{{batch}}.log",
        script:
            "../scripts/leaderboard_batch.py"

    rule leaderboard:
        """leaderboard.csv (deterministic rows), its timings, leaderboard.json and paper_figures/<name>/leaderboard.{md,png,pdf}."""
        input:
            csv=expand(f"{POP_DIR}/leaderboard/{{batch}}.csv", batch=POP_BATCH_IDS),
            timings=expand(f"{POP_DIR}/leaderboard/{{batch}}.timings.csv", batch=POP_BATCH_IDS),
        output:
            **leaderboard_outputs(),
        params:
            spec=POP_SPEC,
            methods=list(POP.methods),
            control_period=config["simulation"]["control_period"],
        conda:
            "../envs/stt.yaml"
        log:
            f"{POP_DIR}/jobs/leaderboard.log",
        script:
            "../scripts/leaderboard.py"
