# The comparison's baseline over degree x sample step x seed (stt.studies.sweep.claims).
import json

import stt
from stt.io.atomic import write_csv, write_json
from stt.jobs import logged
from stt.studies.sweep import claim_robustness, claim_robustness_summary

with logged(snakemake.log[0]):
    cfg, grid = snakemake.params.cfg, snakemake.params.grid
    cmp = stt.methods.comparison({"comparison": snakemake.params.comparison})
    table, proposed = claim_robustness(stt.Scenario.from_config(cfg), snakemake.input.subject, **grid, comparison=cmp)
    summary = claim_robustness_summary(table, proposed, grid=grid, paper_das=cfg["synthesis"][cmp.baseline])
    write_csv(table, snakemake.output.csv)
    write_json(snakemake.output.summary, summary)
    print(table.drop(columns=["message"]).to_string(index=False))
    print(json.dumps(summary, indent=2, sort_keys=True))
