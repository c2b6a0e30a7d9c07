# A failed condition is a finding (reported in the certificate), not a failed job.
from stt.pipeline import logged, verify

with logged(snakemake.log[0]):
    cert = verify(snakemake.params.cfg, snakemake.input.tube, snakemake.output.certificate)
    print("passed" if cert.passed else "failed:", [n for n, c in cert.conditions.items() if not c.passed])
