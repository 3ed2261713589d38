# The study-wide products (summary.md, the table of how long every job took), then one
# rule per registered drawing job (figure_job in common.smk).

figure_job("summary", "summary", input={"parts": summary_parts()},
           output={"summary": paths.summary(RESULTS)}, params={"study": STUDY},
           report_files={"summary": ("summary.rst", "Summary", "study")})
figure_job("headline", "headline", input={"metrics": headline_metrics()},
           output={"table": paths.headline_table(RESULTS), "png": paths.headline_figure(RESULTS)},
           report_files={"png": ("headline.rst", "Summary", "study")},
           when=bool(headline_metrics()))
figure_job("decision", "decision", input=decision_inputs(),
           output={"table": paths.decision_table(RESULTS), "png": paths.decision_figure(RESULTS)},
           report_files={"png": ("decision.rst", "Summary", "study")},
           when=bool(decision_inputs()))
figure_job("stage_times", "stage_times", input={},  # reads the benchmark files only
           output={"table": paths.stage_times(RESULTS)},
           params={"benchmarks": f"{RESULTS}/benchmarks"},
           report_files={"table": ("stage_times.rst", "Run time", "jobs")},
           after=all_outputs())  # last: after every job whose benchmark it reads
figure_job("provenance", "provenance", input={},  # reads the provenance records only
           output={"table": paths.provenance_table(RESULTS)},  # at the study's root
           after=[*all_outputs(), *(p for j in FIGURE_JOBS.values() for p in j["output"].values())])


for _name, _job in FIGURE_JOBS.items():

    rule:
        name:
            _name
        input:
            *_job["after"],
            **_job["input"],
        output:
            **reported(_job),
        params:
            **_job["params"],
        log:
            f"{RESULTS}/logs/{_name}.log",
        run:
            draw_job(rule, log)


# The reproduction sample (config/reproduce.yaml): rerun here, compared with the committed
# study; its table goes beside that study's results.
if "reproduce" in config:

    rule reproduce:
        input:
            [f"{RESULTS}/{item['file']}" for item in config["reproduce"]["sample"]],
        output:
            md=f"{paths.study(config['reproduce']['of'])}/reproduce.md",
            csv=f"{paths.study(config['reproduce']['of'])}/reproduce.csv",
        params:
            sample=config["reproduce"]["sample"],
        threads: 1
        log:
            f"{RESULTS}/logs/reproduce.log",
        conda:
            "../envs/rombench.yaml"
        script:
            "../scripts/reproduce.py"
