# A failed condition is a finding (reported in the certificate), not a failed job.
import stt
from stt.jobs import logged

with logged(snakemake.log[0]):
    cert = stt.certify(stt.Scenario.from_config(snakemake.params.cfg), snakemake.input.tube,
                       out=snakemake.output.certificate)
    print("passed" if cert.passed else "failed:", [n for n, c in cert.conditions.items() if not c.passed])
