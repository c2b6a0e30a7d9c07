# Figures and the markdown report of a population (stt.studies.population.plots,
# stt.studies.population.report); reads files only. See workflow/rules/population.smk.
from stt.jobs import logged
from stt.studies.population.report import write_report

with logged(snakemake.log[0]):
    write_report(snakemake.input.summary, snakemake.input.claims, spec=snakemake.params.spec,
                 envs_dir=snakemake.params.envs_dir, outputs=dict(snakemake.output.items()))
