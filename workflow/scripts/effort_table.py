from stt.pipeline import effort, logged

with logged(snakemake.log[0]):
    print(effort(dict(snakemake.input.items()), snakemake.output.csv).to_string(index=False))
