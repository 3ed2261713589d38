"""Does a rerun reproduce the committed study? The reproduction sample's verdicts.

``snakemake reproduce --configfile config/config.yaml config/reproduce.yaml`` reruns, in
a scratch study (``study: reproduce``), the jobs that write the files of the config's
``reproduce.sample``; each file is compared with the committed one of the study
``reproduce.of``, row by row on its ``keys``, on its ``values`` columns (of the rows
whose columns equal its ``rows``, where it names a subset the rerun makes), within its
tolerance: ``|rerun - committed| <= rtol * max(|committed|, |rerun|) + atol`` (both NaN,
or both the same infinity, counts as equal; ``atol``, default 0, for values at the
round-off floor, where a relative difference means nothing). Timings are never compared
(they are the only columns a rerun may change freely).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from rombench.errors import ConfigError


def _read(path: Path, columns: list[str], keys: list[str], rows: dict) -> pd.DataFrame:
    if not path.is_file():
        raise FileNotFoundError(f"reproduce: {path} does not exist")
    frame = pd.read_csv(path, keep_default_na=False, na_values=[""])
    missing = [c for c in [*columns, *rows] if c not in frame.columns]
    if missing:
        raise ConfigError(f"reproduce: {path} has no column(s) {missing}")
    for column, value in rows.items():
        frame = frame[frame[column] == value]
    if frame.empty:
        raise ConfigError(f"reproduce: {path} has no rows with {rows}")
    if frame.duplicated(keys).any():
        raise ConfigError(f"reproduce: {path}: the keys {keys} do not identify its rows")
    return frame[columns]


def compare(
    committed,
    rerun,
    keys: list[str],
    values: list[str],
    rtol: float,
    atol: float = 0.0,
    rows: dict | None = None,
) -> dict:
    """One sample item: rows (of those equal to ``rows`` on its columns, all when None)
    matched on ``keys``, rows on one side only, the largest absolute and relative
    difference over the ``values`` columns, and the largest ratio of a difference to its
    tolerance (at most 1: within; see the module)."""
    a = _read(Path(committed), keys + values, keys, rows or {})
    b = _read(Path(rerun), keys + values, keys, rows or {})
    m = a.merge(b, on=keys, how="outer", suffixes=("_committed", "_rerun"), indicator=True)
    both = m[m._merge == "both"]
    worst = {"abs": 0.0, "rel": 0.0, "ratio": 0.0}
    for v in values:
        x = both[f"{v}_committed"].to_numpy(float)
        y = both[f"{v}_rerun"].to_numpy(float)
        same = (x == y) | (np.isnan(x) & np.isnan(y))  # an infinite score on both sides too
        with np.errstate(invalid="ignore"):
            diff = np.where(same, 0.0, np.abs(x - y))
        diff = np.where(np.isnan(diff), np.inf, diff)
        scale = np.maximum(np.abs(np.nan_to_num(x)), np.abs(np.nan_to_num(y)))
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(diff == 0, 0.0, diff / scale)
            ratio = np.where(diff == 0, 0.0, diff / (rtol * scale + atol))
        for key, arr in (("abs", diff), ("rel", rel), ("ratio", ratio)):
            if arr.size:
                worst[key] = max(worst[key], float(np.where(np.isnan(arr), np.inf, arr).max()))
    unmatched = int((m._merge != "both").sum())
    within = unmatched == 0 and len(both) > 0 and worst["ratio"] <= 1.0
    return {
        "rows": len(both),
        "unmatched_rows": unmatched,
        "max_abs_diff": worst["abs"],
        "max_rel_diff": worst["rel"],
        "rtol": rtol,
        "atol": atol,
        "max_diff_over_tolerance": worst["ratio"],
        "verdict": "within" if within else "outside",
    }


def run_time(study_dir) -> dict:
    """The CPU and wall seconds of every job the rerun ran (its benchmark files)."""
    from rombench.io.files import read_benchmark

    runs = [read_benchmark(f) for f in sorted((Path(study_dir) / "benchmarks").rglob("*.tsv"))]
    return {
        "jobs": len(runs),
        "cpu_s": sum(r["cpu_s"] for r in runs),
        "wall_s": sum(r["wall_s"] for r in runs),
    }


def report(sample: list[dict], committed_dir, rerun_dir, out_md, out_csv, context: dict) -> None:
    """Compare every sample item and write the table (CSV and Markdown): quantity, file,
    rows, differences, tolerance, verdict; ``context`` (commit, tree, machine) and the
    rerun's run time head the Markdown."""
    from rombench.io import atomic_write_text
    from rombench.report.tables import markdown

    rows = []
    for item in sample:
        r = compare(
            Path(committed_dir) / item["file"],
            Path(rerun_dir) / item["file"],
            list(item["keys"]),
            list(item["values"]),
            float(item["rtol"]),
            float(item.get("atol", 0.0)),
            item.get("rows"),
        )
        rows.append({"quantity": item["quantity"], "file": item["file"]} | r)
    table = pd.DataFrame(rows)
    atomic_write_text(out_csv, table.to_csv(index=False))
    t = run_time(rerun_dir)
    shown = table.assign(
        max_abs_diff=table.max_abs_diff.map(lambda v: f"{v:.3g}"),
        max_rel_diff=table.max_rel_diff.map(lambda v: f"{v:.3g}"),
        rtol=table.rtol.map(lambda v: f"{v:.0e}"),
        atol=table.atol.map(lambda v: f"{v:.0e}" if v else "0"),
        max_diff_over_tolerance=table.max_diff_over_tolerance.map(lambda v: f"{v:.3g}"),
    )
    within = int((table.verdict == "within").sum())
    head = [
        "# Reproduction sample: the rerun against the committed study",
        "",
        f"{within} of {len(table)} quantities within their tolerance. Rerun: {t['jobs']} "
        f"jobs, {t['cpu_s']:.0f} s of job CPU, {t['wall_s']:.0f} s of job wall time "
        "(summed over jobs); "
        + ", ".join(f"{k} {v}" for k, v in context.items())
        + ". Generated by `snakemake reproduce --configfile config/config.yaml "
        "config/reproduce.yaml` (rombench.report.reproduce).",
        "",
        "",
    ]
    atomic_write_text(out_md, "\n".join(head) + markdown(shown))
