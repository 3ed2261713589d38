"""The workflow as users run it: lint, the conda environment, the figure jobs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from rombench.report import draw as figures

ROOT = Path(__file__).resolve().parents[1]


def test_snakemake_lint_passes():
    out = subprocess.run(
        [sys.executable, "-m", "snakemake", "--lint", "--configfile", "config/smoke.yaml"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Lints for" not in out.stdout + out.stderr


def test_conda_environment_pins_the_same_packages_as_environment_txt():
    pins = [
        line.strip()
        for line in (ROOT / "environment.txt").read_text().splitlines()
        if line.strip() and not line.startswith(("#", "-e"))
    ]
    env = yaml.safe_load((ROOT / "workflow/envs/rombench.yaml").read_text())
    pip = next(d["pip"] for d in env["dependencies"] if isinstance(d, dict))
    assert [p for p in pip if not p.startswith("-e")] == pins


def test_a_figure_job_names_its_missing_stored_result(tmp_path):
    job = {
        "draw": "nodal_error",
        "input": {"fields": str(tmp_path / "fields.h5")},
        "output": {"fig9": str(tmp_path / "fig9.png")},
        "params": {},
    }
    with pytest.raises(FileNotFoundError, match="fields.h5"):
        figures.draw(job)
    assert not (tmp_path / "fig9.png").exists()
