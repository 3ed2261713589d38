"""Same config and seed, same numbers: bitwise for a FOM and the POD, within float tolerance
for torch training (issue 6).

Each computation runs twice in its own fresh Python process (a fresh thread pool and
allocator, as two Snakemake jobs would see), and the results are compared here.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

SCRIPT = textwrap.dedent("""
    import sys
    import numpy as np
    from rombench.rom import ml
    import yaml
    from rombench.config import validate_config
    from rombench.fom.coupling import fluid_solid as fs
    from rombench.fom.scenes import immersed_wall as iw
    from rombench.rom.pod import pod

    seed, out = int(sys.argv[1]), sys.argv[2]
    scene = validate_config(yaml.safe_load(open("config/smoke.yaml")))["scenes"]["immersed_wall"]
    scene["time"] = {"t_end": 0.05, "output_interval": 0.005}
    result = fs.simulate(iw.build_from_config(scene))
    p = result.W[:, 3].reshape(result.W.shape[0], -1)
    b = pod(p, "mean", method="snapshots")
    rng = np.random.default_rng(0)
    x = rng.random((40, 4))
    y = np.column_stack([np.sin(3 * x[:, 0]), x[:, 1] * x[:, 2], x[:, 3] ** 2])
    model = ml.train(x, [y], ml.Architecture(32, 2), ml.TrainSettings(epochs=200, seed=seed))
    np.savez(out, pressure=p, modes=b.modes, sigma=b.singular_values,
             prediction=model.predict(x), loss=model.loss_history)
""")


def run(seed: int, path) -> dict:
    subprocess.run([sys.executable, "-c", SCRIPT, str(seed), str(path)], check=True, cwd=ROOT)
    with np.load(path) as f:
        return dict(f)


@pytest.mark.slow
def test_fom_and_pod_bitwise_and_training_within_tolerance(tmp_path):
    a, b = run(0, tmp_path / "a.npz"), run(0, tmp_path / "b.npz")
    other = run(1, tmp_path / "c.npz")
    assert np.isfinite(a["pressure"]).all() and a["pressure"].std() > 0
    for key in ("pressure", "modes", "sigma"):
        assert np.array_equal(a[key], b[key]), key
    scale = np.abs(a["prediction"]).max()
    assert np.abs(a["prediction"] - b["prediction"]).max() <= 1e-5 * scale
    assert np.allclose(a["loss"], b["loss"], rtol=1e-5)
    # the tolerance is far below what the seed changes, so the comparison can fail
    assert np.abs(a["prediction"] - other["prediction"]).max() > 1e-3 * scale
