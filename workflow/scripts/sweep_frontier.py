import json

import pandas as pd

from stt.atomic import atomic_write_text
from stt.pipeline import logged
from stt.sweep import refine_frontier

with logged(snakemake.log[0]):
    doc = refine_frontier(
        snakemake.params.frontier,
        snakemake.params.groups,
        pd.read_csv(snakemake.input.summary),
        follow=snakemake.params.follow,
    )
    atomic_write_text(snakemake.output.frontier, json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n")
    print({k: v for k, v in doc.items() if k != "groups"})
