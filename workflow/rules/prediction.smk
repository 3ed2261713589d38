# Prediction on the fluid scenes: every NIROM formulation and baseline on each fold of
# prediction.splits (one job per fold), then the scene's comparison tables and figures.


rule prediction_fold:
    input:
        lambda wc: paths.prediction_snapshots(RESULTS, wc.scene),
    output:
        h5=f"{RESULTS}/{{scene}}/prediction/{{split}}/fold{{fold}}.h5",
        csv=f"{RESULTS}/{{scene}}/prediction/{{split}}/fold{{fold}}.csv",
    wildcard_constraints:
        scene="immersed_wall|blasting",
        split="leave_one_run_out|time_extrapolation|nirom_case",
        fold=r"[0-9]+",
    params:
        scene=lambda wc: prediction_params(wc.scene),
    threads: 1
    log:
        f"{RESULTS}/logs/prediction_fold_{{scene}}/{{split}}_fold{{fold}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/prediction_fold_{{scene}}/{{split}}_fold{{fold}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/prediction_fold.py"


for _scene in FLUID_SCENES:
    figure_job(
        f"prediction_{_scene}", "prediction_report",
        input={**{f"fold_{s}_{k}": f for (s, k), f in prediction_files(_scene).items()},
               **{f"h5_{s}_{k}": f.replace(".csv", ".h5")
                  for (s, k), f in prediction_files(_scene).items()}},
        output=prediction_outputs(_scene),
        params={"name": _scene,
                "figure_run": scene_cfg(_scene)["prediction"]["figure_run"]},
        when="prediction" in scene_cfg(_scene)["methods"])
