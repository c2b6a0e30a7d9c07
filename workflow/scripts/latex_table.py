import pandas as pd

from stt.atomic import atomic_write_text
from stt.jobs import logged
from stt.report import table_tex

with logged(snakemake.log[0]):
    atomic_write_text(snakemake.output.tex, table_tex(pd.read_csv(snakemake.input.csv), methods=snakemake.params.methods))
