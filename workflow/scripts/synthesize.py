from stt.pipeline import logged, synthesize

with logged(snakemake.log[0]):
    stats = synthesize(snakemake.params.cfg, snakemake.params.method, snakemake.output.tube)
    print({k: stats[k] for k in ("status", "solve_time_s") if k in stats})
