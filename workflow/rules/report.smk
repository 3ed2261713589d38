# The study-wide products: summary.md and the table of how long every job took.

_job = figure_job("summary", "summary", input={"parts": summary_parts()},
                  output={"summary": f"{RESULTS}/summary.md"}, params={"study": STUDY},
                  report_files={"summary": ("summary.rst", "Summary", "study")})


rule summary:
    input:
        **_job["input"],
    output:
        **reported(_job),
    params:
        **_job["params"],
    log:
        f"{RESULTS}/logs/summary.log",
    run:
        draw_job(rule, log)


_job = figure_job("stage_times", "stage_times", input={},  # reads the benchmark files only
                  output={"table": f"{RESULTS}/tables/stage_times.csv"},
                  params={"benchmarks": f"{RESULTS}/benchmarks"},
                  report_files={"table": ("stage_times.rst", "Run time", "jobs")})


rule stage_times:
    input:
        all_outputs(),  # last: after every job whose benchmark it reads
    output:
        **reported(_job),
    params:
        **_job["params"],
    log:
        f"{RESULTS}/logs/stage_times.log",
    run:
        draw_job(rule, log)
