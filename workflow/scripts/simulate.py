import stt
from stt.jobs import logged

with logged(snakemake.log[0]):
    log = stt.simulate(
        stt.Scenario.from_config(snakemake.params.cfg),
        snakemake.input.tube,
        saturated=snakemake.params.saturated,
        method=snakemake.params.method,
        out=snakemake.output.log,
    )
    print(log.status, log.events)
