from rombench.io.provenance import start_job
from rombench.stages.grom import podml_fold_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
w = sm.wildcards
# a comparison job trains the basis sizes it compares; a Table 2 job every size
comparison = hasattr(w, "split")
podml_fold_stage(
    sm.params.scene,
    sm.input[0],
    int(w.fold),
    sm.output[0],
    threads=sm.threads,
    split=getattr(w, "split", "kfold"),
    recipe=getattr(w, "recipe", "paper"),
    basis_sizes=sm.params.scene["comparison"]["basis_sizes"] if comparison else None,
)
