rule robustness:
    """The feasibility condition tested: the studied method's tube (both alpha modes, and a fast
    and a weak-actuator variant) with the saturated PPC under seeded random and
    worst-case disturbances bounded by d_up (stt.studies.robustness)."""
    output:
        summary=f"{RESULTS}/robustness.csv",
        runs=f"{RESULTS}/robustness_runs.csv",
    params:
        cfg=canonical(
            {
                **sections("task", "system", "controller", "simulation", "robustness"),
                "synthesis": {STUDIED: config["synthesis"][STUDIED]},
            }
        ),
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/robustness.log",
    benchmark:
        f"{RESULTS}/benchmarks/robustness.tsv"
    script:
        "../scripts/robustness.py"
