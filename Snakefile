# Regenerates every artifact of Patra & Krishna, "Actuator-Aware Spatiotemporal Tube
# Synthesis for Temporal Reach-Avoid-Stay Tasks", from one config.
#   snakemake -j2                                   # the paper run
#   snakemake -j2 --configfile config/sweeps/u_max.yaml   # a sweep (see README)
#   snakemake -j2 --configfile config/populations/paper.yaml   # a population (see README)
from snakemake.utils import min_version

min_version("9.0")

configfile: "config/config.yaml"


# snakemake --report paper_figures/report.zip: captions in workflow/report/.
report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/synthesis.smk"
include: "workflow/rules/simulation.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/limit.smk"
include: "workflow/rules/robustness.smk"
include: "workflow/rules/sweep.smk"
include: "workflow/rules/paper.smk"
include: "workflow/rules/population.smk"


# A config with a `sweep` section (config/sweeps/*.yaml) builds that sweep instead, one
# with a `population` section (config/populations/*.yaml) that population.
rule all:
    default_target: True
    input:
        (
            sweep_artifacts()
            if "sweep" in config
            else population_artifacts() if "population" in config else paper_artifacts()
        ),
