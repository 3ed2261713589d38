"""The README is the front door: its quick-start lines and its headline table are true."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

from rombench import paths
from rombench.config import load_and_validate
from rombench.io.tables import read_metrics
from rombench.report.headline import headline_table
from rombench.report.tables import markdown

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def generated_headline() -> str:
    """The headline table of the committed paper-size results (results/paper), as
    `python -m rombench headline config/config.yaml` writes it."""
    cfg = load_and_validate(ROOT / "config" / "config.yaml")
    results = str(ROOT / paths.study(cfg["study"]))
    return markdown(headline_table([read_metrics(f) for f in paths.metrics_files(results, cfg)]))


def test_the_readme_headline_table_is_the_generated_one():
    block = re.search(r"<!-- headline:start -->\n(.*?)<!-- headline:end -->", README, re.DOTALL)
    assert block, "README.md has no <!-- headline:start --> ... <!-- headline:end --> block"
    assert block.group(1) == generated_headline()
    assert (ROOT / "results/paper/tables/headline.md").read_text() == generated_headline()


def test_the_readme_decision_table_is_the_generated_one():
    """The README's "which surrogate" table is generated from the committed selected
    tables (every number it quotes equals theirs at the printed precision), as
    `python -m rombench decision config/config.yaml` writes it."""
    from rombench.report import decision as dc

    cfg = load_and_validate(ROOT / "config" / "config.yaml")
    inputs = paths.decision_inputs(str(ROOT / paths.study(cfg["study"])), cfg)
    md = dc.markdown(dc.decision_table(dc.read_candidates(inputs)))
    block = re.search(r"<!-- decision:start -->\n(.*?)<!-- decision:end -->", README, re.DOTALL)
    assert block, "README.md has no <!-- decision:start --> ... <!-- decision:end --> block"
    assert block.group(1) == md
    assert (ROOT / "results/paper/tables/decision.md").read_text() == md


def test_the_readme_starts_with_the_install_and_test_lines():
    head = README.split("\n## ", 1)[0]
    assert "pip install -r environment.txt && snakemake --cores 2" in head
    assert "pip install -r environment.txt && pytest" in head
    assert "snakemake --configfile config/smoke.yaml --cores 2" in head


def test_no_path_outside_the_repository():
    """Users who clone the repository have only the repository: no tracked file cites a
    folder beside it."""
    files = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    outside = re.compile(r"\.\./shared|/work/shared")
    this = Path(__file__).resolve().relative_to(ROOT).as_posix()  # it names the pattern
    offenders = [
        f
        for f in files
        if f != this
        and (ROOT / f).is_file()
        and outside.search((ROOT / f).read_text(encoding="utf-8", errors="ignore"))
    ]
    assert not offenders, offenders


def test_the_headline_has_a_measure_for_every_method_that_writes_metrics():
    """report.headline.MEASURE and paths.METHODS_WITH_METRICS name the same methods."""
    from rombench.report.headline import LABEL, MEASURE

    assert set(MEASURE) == set(LABEL) == set(paths.METHODS_WITH_METRICS)


def test_redrawing_the_headline_from_unchanged_results_writes_the_same_bytes(tmp_path):
    """Figures carry no creation date and tables are deterministic, so a redraw from the
    committed metrics leaves `git status` clean."""
    from rombench.report.headline import write_headline

    results, cfg = ROOT / "results/paper", load_and_validate(ROOT / "config/config.yaml")
    files = paths.metrics_files(str(results), cfg)
    drawn = []
    for k in range(2):
        d = tmp_path / str(k)
        d.mkdir()
        write_headline(files, d / "headline.csv", d / "headline_pareto.png")
        drawn.append({f.name: f.read_bytes() for f in sorted(d.iterdir())})
    assert set(drawn[0]) == {
        "headline.csv",
        "headline.md",
        "headline_pareto.png",
        "headline_pareto.pdf",
    }
    assert drawn[0] == drawn[1]
    # two draws inside one second would agree even with a date: none is written
    assert b"CreationDate" not in drawn[0]["headline_pareto.pdf"]
    assert b"Matplotlib" not in drawn[0]["headline_pareto.png"]


def test_every_link_of_the_front_door_and_the_docs_resolves():
    """A relative link in README.md, config/README.md or docs/*.md names a file that is
    in the repository (images included)."""
    pages = [ROOT / "README.md", ROOT / "config/README.md", *sorted((ROOT / "docs").glob("*.md"))]
    broken = []
    for page in pages:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8")):
            if "://" not in target and not (page.parent / target).exists():
                broken.append(f"{page.relative_to(ROOT)}: {target}")
    assert not broken, broken


def test_the_citation_file_names_the_licence_and_both_papers():
    import yaml

    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert cff["cff-version"] == "1.2.0" and cff["license"] == "BSD-3-Clause"
    assert (ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")
    titles = " ".join(r["title"] for r in cff["references"])
    assert "vaginal deformations" in titles and "application to blasting" in titles


def test_the_readme_is_a_front_door_of_at_most_200_lines():
    assert len(README.splitlines()) <= 200
