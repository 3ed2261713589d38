# The [NIROM] study on the fluid scenes: POD energies and costs, one job per case, report.


for _scene in FLUID_SCENES:

    rule:
        name:
            f"nirom_pod_{_scene}"
        input:
            paths.snapshots(RESULTS, _scene),
        output:
            h5=paths.fluid_pod(RESULTS, _scene),
            csv=f"{RESULTS}/{_scene}/pod/singular_values.csv",
        params:
            scene=nirom_params(_scene),
        threads: 1
        log:
            f"{RESULTS}/logs/nirom_pod_{_scene}.log",
        benchmark:
            f"{RESULTS}/benchmarks/nirom_pod_{_scene}.tsv"
        conda:
            "../envs/rombench.yaml"
        script:
            "../scripts/nirom_pod.py"

    rule:
        name:
            f"nirom_case_{_scene}"
        input:
            paths.snapshots(RESULTS, _scene),
        output:
            h5=f"{RESULTS}/{_scene}/nirom/{{case}}.h5",
            csv=f"{RESULTS}/{_scene}/nirom/{{case}}.csv",
            status=f"{RESULTS}/{_scene}/nirom/{{case}}_status.csv",
        params:
            scene=nirom_params(_scene, case=lambda wc: wc.case),
            case=lambda wc: wc.case,
        threads: 1
        log:
            f"{RESULTS}/logs/nirom_case_{_scene}_{{case}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/nirom_case_{_scene}_{{case}}.tsv"
        conda:
            "../envs/rombench.yaml"
        script:
            "../scripts/nirom_case.py"

    figure_job(
        f"report_nirom_{_scene}", "nirom_report",
        input={"snapshots": paths.snapshots(RESULTS, _scene),
               "pod": paths.fluid_pod(RESULTS, _scene),
               **{f"case_{c}": f"{RESULTS}/{_scene}/nirom/{c}.h5" for c in nirom_cases(_scene)}},
        output=nirom_outputs(_scene),
        params={"scene": nirom_params(_scene)(), "name": _scene},
        report_files=nirom_report_files(_scene),
        when="nirom" in scene_cfg(_scene)["methods"])
