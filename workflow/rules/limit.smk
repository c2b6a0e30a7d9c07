rule effort_limit:
    """The least integral of |u|^2 dt any input needs for the task (direct transcription)."""
    input:
        # The tubes' centres are starts of the non-convex problem.
        tubes=expand(f"{RESULTS}/tubes/{{method}}.json", method=METHODS),
    output:
        json=report(
            f"{RESULTS}/effort_limit.json",
            caption="../report/effort_limit.rst",
            category="Tables",
            labels={"artifact": "effort_limit.json"},
        ),
    params:
        cfg=sections("task", "system.model", "system.u3", "controller.u_max", "simulation"),
        methods=METHODS,
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/effort-limit.log",
    benchmark:
        f"{RESULTS}/benchmarks/effort-limit.tsv"
    script:
        "../scripts/effort_limit.py"
