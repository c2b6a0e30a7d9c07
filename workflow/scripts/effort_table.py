import stt
from stt.jobs import logged

with logged(snakemake.log[0]):
    print(stt.tabulate(dict(snakemake.input.items()), csv=snakemake.output.csv).to_string(index=False))
