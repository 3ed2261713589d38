"""``python -m rombench``: the stages run without Snakemake; bad input exits 2, named."""

from __future__ import annotations

from pathlib import Path

import pytest

from rombench.cli import main

ROOT = Path(__file__).resolve().parents[1]
SMOKE = str(ROOT / "config" / "smoke.yaml")


def test_help_lists_the_fluid_stages(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for stage in (
        "fom-immersed-wall",
        "fom-blasting-run",
        "fom-blasting-gather",
        "nirom-pod",
        "nirom-case",
        "stability",
    ):
        assert stage in out


def test_unknown_case_and_run_exit_2_naming_them(capsys):
    assert main(["nirom-case", SMOKE, "immersed_wall", "zz", "x.h5", "y.h5"]) == 2
    assert "nirom.cases has no case 'zz'" in capsys.readouterr().err
    assert main(["fom-blasting-run", SMOKE, "nope", "out.h5"]) == 2
    assert "runs has no run 'nope'" in capsys.readouterr().err


def test_validate_prints_the_filled_config(capsys):
    assert main(["validate", SMOKE]) == 0
    assert "stability:" in capsys.readouterr().out


def test_one_stability_family_runs_from_a_config_file(tmp_path, capsys):
    out = tmp_path / "pod.csv"
    assert main(["stability", SMOKE, "pod", str(out)]) == 0
    table = out.read_text()
    assert table.startswith("family,case,verdict,note") and "svd, spectrum to 1e-14" in table
    assert main(["stability", SMOKE, "gpu", str(tmp_path / "gpu.csv")]) == 2
    assert "stability family 'gpu' cannot run" in capsys.readouterr().err
    assert main(["stability", SMOKE, "ml", str(tmp_path / "ml.csv")]) == 2
    assert "give --snapshots torn_spheroid=FILE" in capsys.readouterr().err


def test_toy_scene_runs_fom_pod_and_grom_from_the_command_line(tmp_path, capsys):
    toy = str(ROOT / "config" / "toy.yaml")
    snaps, basis = str(tmp_path / "s.h5"), str(tmp_path / "pod.h5")
    assert main(["fom-spring-chain", toy, snaps]) == 0
    assert main(["pod", toy, snaps, basis, "--scene", "spring_chain"]) == 0
    assert (
        main(
            [
                "grom",
                toy,
                snaps,
                basis,
                str(tmp_path / "e.csv"),
                str(tmp_path / "m.csv"),
                "--scene",
                "spring_chain",
            ]
        )
        == 0
    )
    assert "spring_chain" in (tmp_path / "m.csv").read_text()
    # the default scene is torn_spheroid, which the toy config does not have
    assert main(["pod", toy, snaps, basis]) == 2
    assert "scenes.torn_spheroid is not configured" in capsys.readouterr().err
    # the chain's snapshots given to a torn_spheroid config: named, exit 2
    assert main(["pod", SMOKE, snaps, basis]) == 2
    assert "snapshots of scene 'spring_chain'" in capsys.readouterr().err


def test_every_stage_function_the_workflow_runs_has_a_cli_stage():
    """Each stage function a workflow script calls is called by a CLI handler too (the
    report jobs are Snakemake-only, and --help says so)."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    cli = (root / "src/rombench/cli.py").read_text()
    called = set()
    for script in (root / "workflow/scripts").glob("*.py"):
        for module, name in re.findall(
            r"^from rombench\.stages\.(\w+) import (\w+)", script.read_text(), re.MULTILINE
        ):
            called.add((module, name))
    missing = [
        f"{m}.{n}"
        for m, n in sorted(called)
        if not re.search(rf"(\b{m}\.{n}\(|from rombench\.stages\.{m} import [\w, ]*\b{n}\b)", cli)
    ]
    assert not missing, missing
    assert "Snakemake-only: the report jobs" in cli
