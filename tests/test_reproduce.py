"""The reproduction sample (rombench.report.reproduce, config/reproduce.yaml)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from rombench.config import validate_config
from rombench.errors import ConfigError
from rombench.report import reproduce

ROOT = Path(__file__).resolve().parents[1]


def _write(tmp_path, name, frame) -> Path:
    path = tmp_path / f"{name}.csv"
    frame.to_csv(path, index=False)
    return path


def test_a_rerun_is_within_its_tolerance_only_where_every_row_matches(tmp_path):
    """Relative differences per value against a hand count: 1e-12 passes 1e-10, 1e-6 does
    not; NaN on both sides is equal, on one side it is not; a row on one side only fails
    the item; timings (columns not named) are never compared."""
    committed = pd.DataFrame({"k": [1, 2, 3], "e": [1.0, 2.0, np.nan], "cpu_s": [1.0, 1.0, 1.0]})
    a = _write(tmp_path, "a", committed)
    close = committed.assign(e=[1.0 + 1e-12, 2.0, np.nan], cpu_s=[5.0, 6.0, 7.0])
    r = reproduce.compare(a, _write(tmp_path, "b", close), ["k"], ["e"], 1e-10)
    assert r["verdict"] == "within" and r["rows"] == 3 and r["unmatched_rows"] == 0
    assert r["max_rel_diff"] == pytest.approx(1e-12, rel=1e-3)
    far = committed.assign(e=[1.0, 2.0 * (1 + 1e-6), np.nan])
    r = reproduce.compare(a, _write(tmp_path, "c", far), ["k"], ["e"], 1e-10)
    assert r["verdict"] == "outside" and r["max_rel_diff"] == pytest.approx(1e-6, rel=1e-3)
    infinite = pd.DataFrame({"k": [1, 2], "e": [np.inf, 1.0]})  # a diverged candidate's score
    b = _write(tmp_path, "i0", infinite)
    assert reproduce.compare(b, b, ["k"], ["e"], 1e-10)["max_abs_diff"] == 0.0
    r = reproduce.compare(b, _write(tmp_path, "i1", infinite.assign(e=[1.0, 1.0])), ["k"], ["e"], 1)
    assert r["verdict"] == "outside" and r["max_abs_diff"] == np.inf
    one_nan = committed.assign(e=[1.0, np.nan, np.nan])
    r = reproduce.compare(a, _write(tmp_path, "d", one_nan), ["k"], ["e"], 1e-10)
    assert r["verdict"] == "outside" and r["max_rel_diff"] == np.inf
    tiny = pd.DataFrame({"k": [1], "e": [2e-11]})  # at the round-off floor: atol decides
    b, c = _write(tmp_path, "t0", tiny), _write(tmp_path, "t1", tiny.assign(e=2e-11 + 1e-17))
    assert reproduce.compare(b, c, ["k"], ["e"], 1e-10)["verdict"] == "outside"
    r = reproduce.compare(b, c, ["k"], ["e"], 1e-10, atol=1e-15)
    assert r["verdict"] == "within" and r["max_diff_over_tolerance"] == pytest.approx(0.01, 1e-3)
    fewer = committed.iloc[:2]
    r = reproduce.compare(a, _write(tmp_path, "f", fewer), ["k"], ["e"], 1e-10)
    assert r["verdict"] == "outside" and r["unmatched_rows"] == 1


def test_bad_sample_items_are_refused_naming_the_file_and_the_column(tmp_path):
    a = _write(tmp_path, "a", pd.DataFrame({"k": [1, 1], "e": [1.0, 2.0]}))
    with pytest.raises(ConfigError, match="do not identify its rows"):
        reproduce.compare(a, a, ["k"], ["e"], 1e-10)
    b = _write(tmp_path, "b", pd.DataFrame({"k": [1, 2], "e": [1.0, 2.0]}))
    with pytest.raises(ConfigError, match=r"b\.csv has no column\(s\) \['x'\]"):
        reproduce.compare(b, b, ["k"], ["x"], 1e-10)
    with pytest.raises(FileNotFoundError, match="nothing.csv"):
        reproduce.compare(b, tmp_path / "nothing.csv", ["k"], ["e"], 1e-10)
    with pytest.raises(ConfigError, match=r"no rows with \{'k': 3\}"):
        reproduce.compare(b, b, ["k"], ["e"], 1e-10, rows={"k": 3})


def test_a_sample_of_part_of_a_file_compares_only_that_part(tmp_path):
    """``rows`` picks the part of the committed file the rerun makes: the rows of the
    other part, absent from the rerun, are not counted as unmatched."""
    committed = pd.DataFrame({"arch": ["a", "a", "b"], "k": [1, 2, 1], "e": [1.0, 2.0, 3.0]})
    rerun = committed.iloc[:2]
    a, b = _write(tmp_path, "a", committed), _write(tmp_path, "b", rerun)
    keys = ["arch", "k"]
    assert reproduce.compare(a, b, keys, ["e"], 1e-10)["unmatched_rows"] == 1
    r = reproduce.compare(a, b, keys, ["e"], 1e-10, rows={"arch": "a"})
    assert r["verdict"] == "within" and r["rows"] == 2 and r["unmatched_rows"] == 0


def test_the_declared_sample_names_committed_files_whose_keys_identify_their_rows():
    """config/reproduce.yaml after config/config.yaml validates, is a scratch study, and
    each item's committed file has its key and value columns, the keys unique: the
    committed study compared with itself is within every tolerance."""
    from snakemake.utils import update_config

    merged = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    update_config(merged, yaml.safe_load((ROOT / "config/reproduce.yaml").read_text()))
    cfg = validate_config(merged)
    assert cfg["study"] == "reproduce" and cfg["reproduce"]["of"] == "paper"
    for item in cfg["reproduce"]["sample"]:
        path = ROOT / "results" / "paper" / item["file"]
        r = reproduce.compare(
            path, path, item["keys"], item["values"], item["rtol"], item["atol"], item.get("rows")
        )
        assert r["verdict"] == "within" and r["max_rel_diff"] == 0.0, item["file"]
