# rombench: FOM snapshots -> POD -> ROMs / ML -> metrics, figures and tables.
# Run: snakemake --cores 2                        (the paper study, config/config.yaml)
#      snakemake --configfile config/smoke.yaml --cores 2   (the reduced smoke study)
from rombench import paths
from rombench.config import validate_config

# The paper study is the default; a --configfile replaces it (rather than being merged
# into it, which would leave e.g. the paper's parameter sets in the smoke study).
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"


# Validate at start-up (unknown keys, wrong types, bad values fail here, naming the key),
# and fill in the schema's defaults.
config.update(validate_config(config))

STUDY = config["study"]


report: "workflow/report/workflow.rst"  # snakemake --report results/{study}/report.html

RESULTS = paths.study(STUDY)


include: "workflow/rules/common.smk"


# A scene's FOM rules read its config as they are defined: included only if it is run.
if has_scene("torn_spheroid"):

    include: "workflow/rules/fom.smk"


if has_scene("spring_chain"):

    include: "workflow/rules/spring_chain.smk"


if STATIC:

    include: "workflow/rules/grom.smk"



include: "workflow/rules/fluid.smk"
include: "workflow/rules/nirom.smk"
include: "workflow/rules/prediction.smk"
include: "workflow/rules/stability.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        all_outputs(),
        paths.stage_times(RESULTS),
        paths.provenance_table(RESULTS),
    default_target: True


rule figures:
    """Redraw every figure and table, and summary.md, from the stored results: no FOM or
    model runs; a job whose stored results are missing is skipped, and named in the error
    at the end. Without outputs, it runs whenever asked."""
    localrule: True
    log:
        f"{RESULTS}/logs/figures.log",
    run:
        draw_all(FIGURE_JOBS, log)
