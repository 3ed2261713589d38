# The [GROM] methods on every static scene of the config ({scene}: torn_spheroid, or a
# scene added as docs/extending.md says): POD -> G-ROM; ML and POD-ML with k-fold
# cross validation (one job per architecture and fold); gather; figures and tables.


wildcard_constraints:
    scene="|".join(STATIC),


rule pod_displacement:
    input:
        paths.snapshots(RESULTS, "{scene}"),
    output:
        paths.displacement_basis(RESULTS, "{scene}"),
    params:
        scene=static_params("pod"),
    threads: 1
    log:
        f"{RESULTS}/logs/pod_displacement_{{scene}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/pod_displacement_{{scene}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/pod_displacement.py"


rule grom:
    input:
        snapshots=paths.snapshots(RESULTS, "{scene}"),
        basis=paths.displacement_basis(RESULTS, "{scene}"),
    output:
        errors=f"{RESULTS}/{{scene}}/grom/errors.csv",
        metrics=f"{RESULTS}/{{scene}}/grom/metrics.csv",
        projections=f"{RESULTS}/{{scene}}/grom/projections.csv",
    params:
        scene=static_params("pod", "grom"),
    threads: 1
    log:
        f"{RESULTS}/logs/grom_{{scene}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/grom_{{scene}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/grom.py"


rule ml_fold:
    input:
        paths.snapshots(RESULTS, "{scene}"),
    output:
        f"{RESULTS}/{{scene}}/ml/{{width}}x{{depth}}/fold{{fold}}.h5",
    wildcard_constraints:
        width=r"[0-9]+",
        depth=r"[0-9]+",
        fold=r"[0-9]+",
    params:
        scene=static_params("ml"),
    threads: 1
    log:
        f"{RESULTS}/logs/ml_fold_{{scene}}/{{width}}x{{depth}}_fold{{fold}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/ml_fold_{{scene}}/{{width}}x{{depth}}_fold{{fold}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/ml_fold.py"


rule podml_fold:
    input:
        paths.snapshots(RESULTS, "{scene}"),
    output:
        f"{RESULTS}/{{scene}}/podml/fold{{fold}}.h5",
    wildcard_constraints:
        fold=r"[0-9]+",
    params:
        scene=static_params("pod", "ml"),
    threads: 1
    log:
        f"{RESULTS}/logs/podml_fold_{{scene}}/fold{{fold}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/podml_fold_{{scene}}/fold{{fold}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/podml_fold.py"


rule ml_gather:
    input:
        snapshots=paths.snapshots(RESULTS, "{scene}"),
        ml=ml_fold_files,
        podml=podml_fold_files,
    output:
        errors_ml=f"{RESULTS}/{{scene}}/ml/errors.csv",
        errors_podml=f"{RESULTS}/{{scene}}/podml/errors.csv",
        metrics=f"{RESULTS}/{{scene}}/ml/metrics.csv",
    params:
        scene=static_params("ml"),
    log:
        f"{RESULTS}/logs/ml_gather_{{scene}}.log",
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/ml_gather.py"


rule comparison_networks:
    input:
        snapshots=paths.snapshots(RESULTS, "{scene}"),
        folds=lambda wc: split_network_folds(wc.scene, wc.split),
    output:
        errors=f"{RESULTS}/{{scene}}/comparison/{{split}}/networks_errors.csv",
        costs=f"{RESULTS}/{{scene}}/comparison/{{split}}/networks_costs.csv",
        selection=f"{RESULTS}/{{scene}}/comparison/{{split}}/networks_selection.csv",
    wildcard_constraints:
        split="kfold|leave_one_set_out|pressure_extrapolation",
    params:
        scene=static_params("pod", "ml", "comparison"),
    threads: 1
    log:
        f"{RESULTS}/logs/comparison_networks_{{scene}}/{{split}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/comparison_networks_{{scene}}/{{split}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/comparison_networks.py"


for _scene in STATIC:
    _base = f"{RESULTS}/{_scene}"
    figure_job(
        f"report_{_scene}", "grom_report",
        input={"snapshots": paths.snapshots(RESULTS, _scene),
               "basis": paths.displacement_basis(RESULTS, _scene),
               "grom": f"{_base}/grom/metrics.csv", "grom_errors": f"{_base}/grom/errors.csv",
               "grom_projections": f"{_base}/grom/projections.csv",
               "ml": f"{_base}/ml/metrics.csv", "ml_errors": f"{_base}/ml/errors.csv",
               "podml_errors": f"{_base}/podml/errors.csv"},
        output={"metrics": paths.metrics(RESULTS, _scene),
                "table1": f"{_base}/tables/table1_parameter_sets.csv",
                "table2": f"{_base}/tables/table2_cost_and_error.csv",
                "fig6": f"{_base}/figures/fig6_pod_energy.png",
                "fig7a": f"{_base}/figures/fig7a_pareto.png",
                "fig7b": f"{_base}/figures/fig7b_grom_error.png",
                "fig8": f"{_base}/figures/fig8_per_snapshot_error.png",
                "projections": f"{_base}/tables/grom_projections.csv",
                "fig_projections": f"{_base}/figures/grom_projections.png",
                "summary": paths.summary_part(RESULTS, _scene)},
        params={"scene": scene_cfg(_scene), "study": STUDY},
        report_files={"table1": ("grom_table1.rst", _scene, "tables"),
                      "table2": ("grom_table2.rst", _scene, "tables"),
                      "fig6": ("grom_fig6.rst", _scene, "POD"),
                      "fig7a": ("grom_fig7a.rst", _scene, "G-ROM, ML, POD-ML"),
                      "fig7b": ("grom_fig7b.rst", _scene, "G-ROM, ML, POD-ML"),
                      "fig8": ("grom_fig8.rst", _scene, "G-ROM, ML, POD-ML"),
                      "fig_projections": ("grom_projections.rst", _scene, "G-ROM")},
        when=set(scene_cfg(_scene)["methods"]) & {"grom", "ml", "podml"})


rule comparison_baselines:
    input:
        paths.snapshots(RESULTS, "{scene}"),
    output:
        errors=f"{RESULTS}/{{scene}}/comparison/{{split}}/errors.csv",
        costs=f"{RESULTS}/{{scene}}/comparison/{{split}}/costs.csv",
        selection=f"{RESULTS}/{{scene}}/comparison/{{split}}/selection.csv",
    wildcard_constraints:
        split="kfold|leave_one_set_out|pressure_extrapolation",
    params:
        scene=static_params("pod", "ml", "comparison"),
    threads: 1
    log:
        f"{RESULTS}/logs/comparison_baselines_{{scene}}/{{split}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/comparison_baselines_{{scene}}/{{split}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/comparison_baselines.py"


rule comparison_galerkin:
    input:
        paths.snapshots(RESULTS, "{scene}"),
    output:
        errors=f"{RESULTS}/{{scene}}/comparison/{{split}}/galerkin/fold{{fold}}_errors.csv",
        costs=f"{RESULTS}/{{scene}}/comparison/{{split}}/galerkin/fold{{fold}}_costs.csv",
    wildcard_constraints:
        split="kfold|leave_one_set_out|pressure_extrapolation",
        fold=r"[0-9]+",
    params:
        scene=static_params("pod", "ml", "comparison"),
    threads: 1
    log:
        f"{RESULTS}/logs/comparison_galerkin_{{scene}}/{{split}}_fold{{fold}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/comparison_galerkin_{{scene}}/{{split}}_fold{{fold}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/comparison_galerkin.py"


# The comparison's networks: every recipe on every split, except the paper recipe on
# kfold, which is the Table 2 jobs above (split_network_folds asks for no such file).
rule ml_split_fold:
    input:
        paths.snapshots(RESULTS, "{scene}"),
    output:
        f"{RESULTS}/{{scene}}/comparison/{{split}}/{{recipe}}/ml/{{width}}x{{depth}}/fold{{fold}}.h5",
    wildcard_constraints:
        split="kfold|leave_one_set_out|pressure_extrapolation",
        recipe="paper|converged",
        width=r"[0-9]+",
        depth=r"[0-9]+",
        fold=r"[0-9]+",
    params:
        scene=static_params("ml", "comparison"),
    threads: 1
    log:
        f"{RESULTS}/logs/ml_split_fold_{{scene}}/{{split}}_{{recipe}}_{{width}}x{{depth}}_fold{{fold}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/ml_split_fold_{{scene}}/{{split}}_{{recipe}}_{{width}}x{{depth}}_fold{{fold}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/ml_fold.py"


rule podml_split_fold:
    input:
        paths.snapshots(RESULTS, "{scene}"),
    output:
        f"{RESULTS}/{{scene}}/comparison/{{split}}/{{recipe}}/podml/fold{{fold}}.h5",
    wildcard_constraints:
        split="kfold|leave_one_set_out|pressure_extrapolation",
        recipe="paper|converged",
        fold=r"[0-9]+",
    params:
        scene=static_params("pod", "ml", "comparison"),
    threads: 1
    log:
        f"{RESULTS}/logs/podml_split_fold_{{scene}}/{{split}}_{{recipe}}_fold{{fold}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/podml_split_fold_{{scene}}/{{split}}_{{recipe}}_fold{{fold}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/podml_fold.py"


for _scene in STATIC:
    _base = f"{RESULTS}/{_scene}"
    _cfg = scene_cfg(_scene)
    _splits = _cfg["comparison"]["splits"]
    figure_job(
        f"comparison_{_scene}", "comparison_report",
        input={"baseline_errors": [f"{_base}/comparison/{s}/errors.csv" for s in _splits],
               "baseline_costs": [f"{_base}/comparison/{s}/costs.csv" for s in _splits],
               "baseline_selection": [f"{_base}/comparison/{s}/selection.csv" for s in _splits],
               **({"grom_errors": f"{_base}/grom/errors.csv"}
                  if "grom" in _cfg["methods"] else {}),
               **galerkin_files(_scene),
               **network_files(_scene)},
        output={"table": f"{_base}/tables/comparison.csv",
                "metrics": paths.comparison_metrics(RESULTS, _scene),
                "full": f"{_base}/tables/comparison_full.csv",
                "selection": f"{_base}/tables/comparison_selection.csv",
                "choices": f"{_base}/tables/comparison_choices.csv",
                "by_load": f"{_base}/tables/comparison_by_load.csv",
                **({"galerkin": f"{_base}/tables/comparison_galerkin.csv"}
                   if galerkin_files(_scene) else {}),
                **({"by_set": f"{_base}/tables/comparison_by_set.csv"}
                   if "leave_one_set_out" in _splits else {}),
                **{f"fig_{s}": f"{_base}/figures/comparison_{s}.png" for s in _splits},
                "summary": f"{_base}/comparison/summary_part.md"},
        params={"scene": _cfg, "name": _scene},
        report_files={"table": ("comparison_table.rst", _scene, "comparison"),
                      **{f"fig_{s}": ("comparison_pareto.rst", _scene, "comparison")
                         for s in _splits}},
        when="pod" in _cfg["methods"])


if has_scene("torn_spheroid"):

    rule nodal_error_torn_spheroid:
        input:
            snapshots=paths.snapshots(RESULTS, "torn_spheroid"),
            basis=paths.displacement_basis(RESULTS, "torn_spheroid"),
            ml=nodal_error_ml_files,
            podml=lambda wc: podml_fold_files(scene="torn_spheroid"),
        output:
            fields=f"{TS}/nodal_error/fields.h5",
            vtu=nodal_error_vtus(),
        params:
            scene=static_params("nodal_error", scene="torn_spheroid"),
        log:
            f"{RESULTS}/logs/nodal_error_torn_spheroid.log",
        conda:
            "../envs/rombench.yaml"
        script:
            "../scripts/nodal_error_torn_spheroid.py"

    figure_job(
        "figure_nodal_error", "nodal_error",
        input={"fields": rules.nodal_error_torn_spheroid.output.fields},
        output={"fig9": f"{TS}/figures/fig9_nodal_error.png"},
        report_files={"fig9": ("grom_fig9.rst", "torn_spheroid", "G-ROM, ML, POD-ML")},
        when=set(scene_cfg("torn_spheroid")["methods"]) >= {"grom", "ml", "podml"})
