# Parameter sweeps (config/sweeps/*.yaml, stt.studies.sweep) and the claim-robustness study.
#
#   snakemake -j2 --configfile config/sweeps/u_max.yaml
#
# With a `sweep` section in the config, `rule all` (Snakefile) targets
# results/sweeps/<name>/{summary.csv,timings.csv,summary.png,summary.pdf[,frontier.json]}.
# Points run in batches: one job per `batch_size` points, one process, the NLP built once.
# Each batch job writes per-point files (points/<id>/{tubes,certificates,logs}/<method>.*,
# point.json) beside its declared outputs, the batch CSVs; a Snakemake output must be a
# pattern shared by all jobs of a rule, and a single rule is what `set-resources:` in
# profiles/slurm addresses. sweep_summary checks that every per-point file exists.
from stt.config.validate import check_claim_robustness

try:
    check_claim_robustness(config)
except ConfigError as exc:
    raise WorkflowError(f"invalid config, no job was run: {exc}") from None


rule claim_robustness:
    """The comparison's baseline (Das et al.) over degree x sample step x Z3 seed against the
    paper run's log of its subject (proposed): does the effort claim of Section Comparison
    depend on Z3's pick?"""
    input:
        subject=f"{RESULTS}/logs/{COMPARISON.subject}.mcap",
    output:
        csv=f"{RESULTS}/claim_robustness.csv",
        summary=f"{RESULTS}/claim_robustness_summary.json",
    params:
        cfg=sections("task", "system", "controller", "synthesis", "simulation"),
        grid=sections("claim_robustness")["claim_robustness"],
        comparison={"subject": COMPARISON.subject, "baselines": list(COMPARISON.baselines)},
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/claim-robustness.log",
    benchmark:
        f"{RESULTS}/benchmarks/claim-robustness.tsv"
    script:
        "../scripts/sweep_claim_robustness.py"


if "sweep" in config:
    # Here, not at the top: the package reaches pandas, which a paper run's parse does without.
    from stt.studies.sweep import batches, expand_sweep, frontier_groups

    try:
        SWEEP, SWEEP_POINTS = expand_sweep(config)
        SWEEP_FRONTIER_GROUPS = frontier_groups(SWEEP, SWEEP_POINTS)
    except ConfigError as exc:
        raise WorkflowError(f"invalid sweep, no job was run: {exc}") from None
    SWEEP_DIR = f"results/sweeps/{SWEEP.name}"
    SWEEP_BATCHES = batches(SWEEP_POINTS, SWEEP.batch_size)
    SWEEP_BATCH_IDS = [f"{i:03d}" for i in range(len(SWEEP_BATCHES))]

    localrules:
        sweep_summary,
        sweep_plot,

    rule sweep_batch:
        """`batch_size` sweep points in one process: synthesis, all-t certificate, unsaturated
        PPC simulation and MCAP log per (point, method); infeasible points are rows, not errors."""
        output:
            csv=f"{SWEEP_DIR}/batches/{{batch}}.csv",
            timings=f"{SWEEP_DIR}/batches/{{batch}}.timings.csv",
        params:
            points=lambda wc: [p.to_params() for p in SWEEP_BATCHES[int(wc.batch)]],
            methods=list(SWEEP.methods),
            points_dir=f"{SWEEP_DIR}/points",
        wildcard_constraints:
            batch=r"\d+",
        conda:
            "../envs/stt.yaml"
        log:
            f"{SWEEP_DIR}/jobs/batch-{{batch}}.log",
        benchmark:
            f"{SWEEP_DIR}/benchmarks/batch-{{batch}}.tsv"
        script:
            "../scripts/sweep_batch.py"

    rule sweep_summary:
        """summary.csv (deterministic, grid order) and timings.csv from the batch CSVs."""
        input:
            csv=expand(f"{SWEEP_DIR}/batches/{{batch}}.csv", batch=SWEEP_BATCH_IDS),
            timings=expand(f"{SWEEP_DIR}/batches/{{batch}}.timings.csv", batch=SWEEP_BATCH_IDS),
        output:
            summary=report(
                f"{SWEEP_DIR}/summary.csv",
                caption="../report/sweep_summary.rst",
                category="Sweep",
                labels={"artifact": "summary.csv"},
            ),
            timings=f"{SWEEP_DIR}/timings.csv",
        params:
            points_dir=f"{SWEEP_DIR}/points",
        conda:
            "../envs/stt.yaml"
        log:
            f"{SWEEP_DIR}/jobs/summary.log",
        script:
            "../scripts/sweep_summary.py"

    rule sweep_plot:
        """Peak |u_i| and sum of squares against the first parameter, one line per method."""
        input:
            summary=f"{SWEEP_DIR}/summary.csv",
        output:
            png=report(
                f"{SWEEP_DIR}/summary.png",
                caption="../report/sweep_plot.rst",
                category="Sweep",
                labels={"artifact": "summary.png"},
            ),
            pdf=f"{SWEEP_DIR}/summary.pdf",
        params:
            plot=canonical(config["sweep"].get("plot") or {}),
            default_x=next(iter(SWEEP_POINTS[0].columns)),
            name=SWEEP.name,
            u_max=ACTUATOR_U_MAX,
        conda:
            "../envs/stt.yaml"
        log:
            f"{SWEEP_DIR}/jobs/plot.log",
        script:
            "../scripts/sweep_plot.py"

    if SWEEP.frontier is not None:

        rule sweep_frontier:
            """Smallest feasible value of the frontier parameter, bisected to `tol` in one process."""
            input:
                summary=f"{SWEEP_DIR}/summary.csv",
            output:
                frontier=f"{SWEEP_DIR}/frontier.json",
            params:
                frontier=canonical(config["sweep"]["frontier"]),
                follow=[list(f) for f in SWEEP.follow],
                groups=SWEEP_FRONTIER_GROUPS,
            conda:
                "../envs/stt.yaml"
            log:
                f"{SWEEP_DIR}/jobs/frontier.log",
            benchmark:
                f"{SWEEP_DIR}/benchmarks/frontier.tsv"
            script:
                "../scripts/sweep_frontier.py"
