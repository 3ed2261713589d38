"""Compare two results trees (e.g. results/smoke before and after a refactoring).

    python tools/compare_results.py OLD_TREE NEW_TREE

Every HDF5 file's datasets and attributes, and every CSV table's values, must be equal,
bit for bit (NaN equal to NaN), apart from what a rerun cannot reproduce: measured times
(names with cpu / wall / timing / offline / online / speed_up / over_ours / max_rss,
or ending in ``_s``), and the provenance attributes (created, git_commit, rombench_version). CSV columns
are compared by name (their order may differ). Markdown tables are checked through their
CSV twins. Figures, logs and Snakemake's benchmark files are not compared.

Exit status 0 when the trees agree, 1 with one line per difference otherwise.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

TIMING = re.compile(r"(cpu|wall|timing|offline|online|speed_up|over_ours|max_rss|_s$|_s/|_s_)")
PROVENANCE = {"created", "git_commit", "rombench_version"}
SKIP_DIRS = {"logs", "benchmarks"}


def equal(a, b) -> bool:
    """Same shape, kind and values, NaN equal to NaN (in float and in object arrays)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
        return False
    if a.dtype.kind in "fc":
        return bool(np.array_equal(a, b, equal_nan=True))
    if a.dtype.kind == "O":
        return bool(pd.Series(a.ravel()).equals(pd.Series(b.ravel())))
    return bool(np.array_equal(a, b))


def compare_h5(a: Path, b: Path) -> list[str]:
    out = []
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:

        def items(f):
            names = {}
            f.visititems(lambda n, o: names.__setitem__(n, o))
            return names

        na, nb = items(fa), items(fb)
        if set(na) != set(nb):
            out.append(
                f"datasets differ: only old {sorted(set(na) - set(nb))}, "
                f"only new {sorted(set(nb) - set(na))}"
            )
        for name in sorted(set(na) & set(nb)):
            oa, ob = na[name], nb[name]
            timed = TIMING.search(name)
            if isinstance(oa, h5py.Dataset) and not timed and not equal(oa[()], ob[()]):
                out.append(f"/{name}: values differ")
        for oa, ob, where in [(fa, fb, "/")] + [
            (na[n], nb[n], f"/{n}") for n in sorted(set(na) & set(nb))
        ]:
            for key in set(oa.attrs) | set(ob.attrs):
                if key in PROVENANCE or TIMING.search(key):
                    continue
                if key not in oa.attrs or key not in ob.attrs:
                    out.append(f"{where} attribute {key!r} only in one")
                elif not equal(oa.attrs[key], ob.attrs[key]):
                    out.append(f"{where} attribute {key!r} differs")
    return out


def compare_csv(a: Path, b: Path) -> list[str]:
    ta, tb = pd.read_csv(a), pd.read_csv(b)
    if set(ta.columns) != set(tb.columns):
        only_old, only_new = set(ta.columns) - set(tb.columns), set(tb.columns) - set(ta.columns)
        return [f"columns differ: only old {sorted(only_old)}, only new {sorted(only_new)}"]
    if len(ta) != len(tb):
        return [f"{len(ta)} rows against {len(tb)}"]
    out = []
    for c in ta.columns:
        if TIMING.search(str(c)):
            continue
        if not equal(ta[c].to_numpy(), tb[c].to_numpy()):
            x, y = ta[c].to_numpy(), tb[c].to_numpy()
            rows = [i for i in range(len(x)) if not equal(x[i : i + 1], y[i : i + 1])]
            out.append(f"column {c!r} differs in {len(rows)} row(s), first {rows[:3]}")
    return out


def main(old: str, new: str) -> int:
    old_root, new_root = Path(old), Path(new)
    problems, compared = [], 0
    for fa in sorted(old_root.rglob("*")):
        rel = fa.relative_to(old_root)
        if not fa.is_file() or SKIP_DIRS & set(rel.parts) or fa.suffix not in (".h5", ".csv"):
            continue
        fb = new_root / rel
        if not fb.exists():
            problems.append(f"{rel}: missing in {new_root}")
            continue
        diffs = compare_h5(fa, fb) if fa.suffix == ".h5" else compare_csv(fa, fb)
        problems += [f"{rel}: {d}" for d in diffs]
        compared += 1
    for fb in sorted(new_root.rglob("*")):
        rel = fb.relative_to(new_root)
        if (
            fb.is_file()
            and fb.suffix in (".h5", ".csv")
            and not SKIP_DIRS & set(rel.parts)
            and not (old_root / rel).exists()
        ):
            problems.append(f"{rel}: new file (not in {old_root})")
    for p in problems:
        print(p)
    print(f"{compared} files compared, {len(problems)} difference(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
