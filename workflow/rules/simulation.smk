rule simulate:
    """Track a tube with the unsaturated PPC (the paper's comparison) -> MCAP."""
    input:
        tube=f"{RESULTS}/tubes/{{method}}.json",
    output:
        log=f"{RESULTS}/logs/{{method}}.mcap",
    params:
        cfg=simulation_params(),
        method=lambda wc: wc.method,
        saturated=False,
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/simulate-{{method}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/simulate-{{method}}.tsv"
    script:
        "../scripts/simulate.py"


rule simulate_saturated:
    """The subject's tube (the paper's reading or the sufficient one) with the saturated PPC of
    eq. control_scheme."""
    input:
        tube=f"{RESULTS}/tubes/{{method}}.json",
    output:
        log=f"{RESULTS}/logs/{{method}}-saturated.mcap",
    params:
        cfg=simulation_params(),
        method=lambda wc: wc.method,
        saturated=True,
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/simulate-{{method}}-saturated.log",
    benchmark:
        f"{RESULTS}/benchmarks/simulate-{{method}}-saturated.tsv"
    script:
        "../scripts/simulate.py"


rule replay_published:
    """The paper's published tube through our simulator, beside its published effort."""
    input:
        reference=config["reference"],
    output:
        table=f"{RESULTS}/replay.csv",
    params:
        cfg=subset(config, ("system.model", "system.u3", "controller", "simulation")),
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/replay-published.log",
    benchmark:
        f"{RESULTS}/benchmarks/replay-published.tsv"
    script:
        "../scripts/replay.py"
