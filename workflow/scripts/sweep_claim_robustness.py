# The Das et al. baseline over degree x sample step x seed (stt.sweep.claim_robustness).
import json

from stt.atomic import atomic_write_text
from stt.pipeline import logged
from stt.sweep import claim_robustness, claim_robustness_summary, write_csv

with logged(snakemake.log[0]):
    cfg, grid = snakemake.params.cfg, snakemake.params.grid
    table, proposed = claim_robustness(cfg, snakemake.input.proposed, **grid)
    summary = claim_robustness_summary(table, proposed, grid=grid, paper_das=cfg["synthesis"]["das"])
    write_csv(table, snakemake.output.csv)
    atomic_write_text(snakemake.output.summary, json.dumps(summary, indent=2, sort_keys=True, allow_nan=False) + "\n")
    print(table.drop(columns=["message"]).to_string(index=False))
    print(json.dumps(summary, indent=2, sort_keys=True))
