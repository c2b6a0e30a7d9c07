# Tube exits are findings (rows of the table), not failed jobs.
from stt.pipeline import logged
from stt.robustness import run_study, write_table

with logged(snakemake.log[0]):
    summary, runs = run_study(snakemake.params.cfg)
    write_table(summary, snakemake.output.summary)
    write_table(runs, snakemake.output.runs)
    print(summary.iloc[:, :10].to_string(index=False))
