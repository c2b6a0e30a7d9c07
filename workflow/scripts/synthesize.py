import stt
from stt.jobs import logged

with logged(snakemake.log[0]):
    scenario = stt.Scenario.from_config(snakemake.params.cfg)
    stats = stt.synthesize(scenario, method=snakemake.params.method, out=snakemake.output.tube).stats
    print({k: stats[k] for k in ("status", "solve_time_s") if k in stats})
