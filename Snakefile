# rombench: FOM snapshots -> POD -> ROMs / ML -> metrics, figures and tables.
# Run: snakemake --cores 2                        (the paper study, config/config.yaml)
#      snakemake --configfile config/smoke.yaml --cores 2   (the reduced smoke study)
from rombench.config import validate_config

configfile: "config/config.yaml"

# Validate at start-up (unknown keys, wrong types, bad values fail here, naming the key),
# and fill in the schema's defaults.
config.update(validate_config(config))

STUDY = config["study"]
RESULTS = f"results/{STUDY}"


include: "workflow/rules/common.smk"
include: "workflow/rules/fom.smk"


rule all:
    input:
        all_outputs(),
    default_target: True
