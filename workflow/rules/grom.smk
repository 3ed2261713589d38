# The [GROM] study on torn_spheroid: POD -> G-ROM; ML and POD-ML with k-fold cross
# validation (one job per architecture and fold); gather; figures and tables.


rule pod_displacement:
    input:
        f"{TS}/fom/snapshots.h5",
    output:
        f"{TS}/pod/displacement_nomean.h5",
    params:
        scene=torn_spheroid_params("pod"),
    threads: 1
    log:
        f"{RESULTS}/logs/pod_displacement.log",
    benchmark:
        f"{RESULTS}/benchmarks/pod_displacement.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/pod_displacement.py"


rule grom:
    input:
        snapshots=f"{TS}/fom/snapshots.h5",
        basis=f"{TS}/pod/displacement_nomean.h5",
    output:
        errors=f"{TS}/grom/errors.csv",
        metrics=f"{TS}/grom/metrics.csv",
    params:
        scene=torn_spheroid_params("pod", "grom"),
    threads: 1
    resources:
        runtime=60,
        mem_mb=4000,
    log:
        f"{RESULTS}/logs/grom.log",
    benchmark:
        f"{RESULTS}/benchmarks/grom.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/grom.py"


rule ml_fold:
    input:
        f"{TS}/fom/snapshots.h5",
    output:
        f"{TS}/ml/{{width}}x{{depth}}/fold{{fold}}.h5",
    wildcard_constraints:
        width=r"[0-9]+",
        depth=r"[0-9]+",
        fold=r"[0-9]+",
    params:
        scene=torn_spheroid_params("ml"),
    threads: 1
    resources:
        runtime=120,
        mem_mb=4000,
    log:
        f"{RESULTS}/logs/ml_fold/{{width}}x{{depth}}_fold{{fold}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/ml_fold/{{width}}x{{depth}}_fold{{fold}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/ml_fold.py"


rule podml_fold:
    input:
        f"{TS}/fom/snapshots.h5",
    output:
        f"{TS}/podml/fold{{fold}}.h5",
    wildcard_constraints:
        fold=r"[0-9]+",
    params:
        scene=torn_spheroid_params("pod", "ml"),
    threads: 1
    resources:
        runtime=60,
        mem_mb=4000,
    log:
        f"{RESULTS}/logs/podml_fold/fold{{fold}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/podml_fold/fold{{fold}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/podml_fold.py"


rule ml_gather:
    input:
        snapshots=f"{TS}/fom/snapshots.h5",
        ml=ml_fold_files,
        podml=podml_fold_files,
    output:
        errors_ml=f"{TS}/ml/errors.csv",
        errors_podml=f"{TS}/podml/errors.csv",
        metrics=f"{TS}/ml/metrics.csv",
    params:
        scene=torn_spheroid_params("ml"),
    log:
        f"{RESULTS}/logs/ml_gather.log",
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/ml_gather.py"


figure_job(
    "report_torn_spheroid", "grom_report",
    input={"snapshots": f"{TS}/fom/snapshots.h5", "basis": f"{TS}/pod/displacement_nomean.h5",
           "grom": f"{TS}/grom/metrics.csv", "grom_errors": f"{TS}/grom/errors.csv",
           "ml": f"{TS}/ml/metrics.csv", "ml_errors": f"{TS}/ml/errors.csv",
           "podml_errors": f"{TS}/podml/errors.csv"},
    output={"metrics": f"{TS}/metrics.csv",
            "table1": f"{TS}/tables/table1_parameter_sets.csv",
            "table2": f"{TS}/tables/table2_cost_and_error.csv",
            "fig6": f"{TS}/figures/fig6_pod_energy.png",
            "fig7a": f"{TS}/figures/fig7a_pareto.png",
            "fig7b": f"{TS}/figures/fig7b_grom_error.png",
            "fig8": f"{TS}/figures/fig8_per_snapshot_error.png",
            "summary": f"{TS}/summary_part.md"},
    params={"scene": scene_cfg("torn_spheroid"), "study": STUDY},
    report_files={"table1": ("grom_table1.rst", "torn_spheroid", "tables"),
                  "table2": ("grom_table2.rst", "torn_spheroid", "tables"),
                  "fig6": ("grom_fig6.rst", "torn_spheroid", "POD"),
                  "fig7a": ("grom_fig7a.rst", "torn_spheroid", "G-ROM, ML, POD-ML"),
                  "fig7b": ("grom_fig7b.rst", "torn_spheroid", "G-ROM, ML, POD-ML"),
                  "fig8": ("grom_fig8.rst", "torn_spheroid", "G-ROM, ML, POD-ML")},
    when=set(scene_cfg("torn_spheroid")["methods"]) & {"grom", "ml", "podml"})


rule nodal_error_torn_spheroid:
    input:
        snapshots=f"{TS}/fom/snapshots.h5",
        basis=f"{TS}/pod/displacement_nomean.h5",
        ml=nodal_error_ml_files,
        podml=podml_fold_files,
    output:
        fields=f"{TS}/nodal_error/fields.h5",
        vtu=nodal_error_vtus(),
    params:
        scene=torn_spheroid_params("nodal_error"),
    log:
        f"{RESULTS}/logs/nodal_error_torn_spheroid.log",
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/nodal_error_torn_spheroid.py"


figure_job(
    "figure_nodal_error", "nodal_error",
    input={"fields": f"{TS}/nodal_error/fields.h5"},
    output={"fig9": f"{TS}/figures/fig9_nodal_error.png"},
    report_files={"fig9": ("grom_fig9.rst", "torn_spheroid", "G-ROM, ML, POD-ML")},
    when=set(scene_cfg("torn_spheroid")["methods"]) >= {"grom", "ml", "podml"})
