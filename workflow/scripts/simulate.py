from stt.pipeline import logged, simulate_to_log

with logged(snakemake.log[0]):
    log = simulate_to_log(
        snakemake.params.cfg,
        snakemake.input.tube,
        snakemake.output.log,
        method=snakemake.params.method,
        saturated=snakemake.params.saturated,
    )
    print(log.status, log.events)
