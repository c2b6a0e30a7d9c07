import pandas as pd

from stt.atomic import atomic_write_text
from stt.jobs import logged
from stt.reproduction import load_json, reproduction_markdown

with logged(snakemake.log[0]):
    methods = snakemake.params.methods
    inputs = dict(snakemake.input.items())
    text = reproduction_markdown(
        effort=pd.read_csv(snakemake.input.effort),
        limit=load_json(snakemake.input.limit),
        replay=pd.read_csv(snakemake.input.replay) if "replay" in snakemake.input.keys() else None,
        robustness=pd.read_csv(inputs["robustness"]) if "robustness" in inputs else None,
        claim_variants=pd.read_csv(inputs["claim_variants"]) if "claim_variants" in inputs else None,
        claim_summary=load_json(inputs["claim_summary"]) if "claim_summary" in inputs else None,
        methods=methods,
        certificates={m: load_json(p) for m, p in zip(methods, snakemake.input.certificates)},
        tubes={m: load_json(p) for m, p in zip(methods, snakemake.input.tubes)},
        published=load_json(snakemake.input.reference),
        u_max=snakemake.params.u_max,
        label=snakemake.params.label,
        simulation=snakemake.params.simulation,
    )
    atomic_write_text(snakemake.output.md, text)
