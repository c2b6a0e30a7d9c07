import pandas as pd

from stt.pipeline import logged
from stt.sweep import plot_summary

with logged(snakemake.log[0]):
    plot_summary(
        pd.read_csv(snakemake.input.summary),
        snakemake.params.plot,
        default_x=snakemake.params.default_x,
        name=snakemake.params.name,
        out_png=snakemake.output.png,
        out_pdf=snakemake.output.pdf,
    )
