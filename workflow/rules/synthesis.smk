rule synthesize:
    """A tube per method: the paper's NLP (proposed) or the Das et al. Z3 baseline."""
    output:
        tube=f"{RESULTS}/tubes/{{method}}.json",
    params:
        cfg=lambda wc: synthesis_params(wc.method),
        method=lambda wc: base_method(wc.method),
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/synthesize-{{method}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/synthesize-{{method}}.tsv"
    script:
        "../scripts/synthesize.py"


rule certify:
    """All-t certificate of a tube (hull bounds with subdivision, not samples)."""
    input:
        tube=f"{RESULTS}/tubes/{{method}}.json",
    output:
        certificate=f"{RESULTS}/certificates/{{method}}.json",
    params:
        cfg=lambda wc: certificate_params(wc.method),
    conda:
        "../envs/stt.yaml"
    log:
        f"{RESULTS}/jobs/certify-{{method}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/certify-{{method}}.tsv"
    script:
        "../scripts/certify.py"
