from stt.atomic import atomic_write_text
from stt.pipeline import logged
from stt.replay import load_published, replay, residual_table
from stt.simulate import simulation_options_from_config

with logged(snakemake.log[0]):
    cfg = snakemake.params.cfg
    replayed = replay(
        load_published(snakemake.input.reference),
        K=cfg["controller"]["K"],
        u_max=cfg["controller"]["u_max"],
        options=simulation_options_from_config(cfg, 2),
    )
    table = residual_table(replayed).assign(status=replayed.attrs["status"])
    atomic_write_text(snakemake.output.table, table.to_csv(index=False, float_format="%.9g", lineterminator="\n"))
    print(table.to_string(index=False))
