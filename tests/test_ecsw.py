"""ECSW's element weights (rom/ecsw.py): non-negative, sparse, to the tolerance asked."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import nnls

from rombench.rom import ecsw


@pytest.fixture
def contributions():
    """Five snapshots, 80 elements, l = 4: element contributions smooth along the mesh
    (cosines of decaying amplitude), so a few weighted elements carry the sums, more of
    them for a tighter tolerance."""
    rng = np.random.default_rng(0)
    x = np.linspace(0, 1, 80)
    modes = np.stack([np.cos(np.pi * k * x) * 10.0 ** (-k / 3) for k in range(20)], axis=1)
    return np.einsum("ek,ikl->iel", modes, rng.standard_normal((5, 20, 4)))


def test_weights_meet_the_tolerance_are_non_negative_and_fewer_for_a_looser_one(contributions):
    G, b = ecsw.training_system(contributions)
    assert G.shape == (5 * 4, 80)
    np.testing.assert_allclose(b, contributions.sum(axis=1).ravel())
    sampled = []
    for tau in (1e-2, 1e-4, 1e-8):
        w = ecsw.nnls_to_tolerance(G, b, tau)
        assert np.all(w.weights > 0) and w.relative_residual <= tau
        assert np.linalg.norm(G @ w.dense() - b) <= tau * np.linalg.norm(b)
        sampled.append(w.elements.size)
    assert sampled[0] < sampled[1] < sampled[2] < 80  # sparse, denser as tau falls


def test_where_the_tolerance_cannot_be_met_it_stops_at_the_nnls_optimum():
    """b outside the cone of G's columns: the residual of scipy's NNLS, weights >= 0."""
    rng = np.random.default_rng(1)
    G = rng.uniform(size=(30, 12))
    b = rng.standard_normal(30)
    w = ecsw.nnls_to_tolerance(G, b, 1e-6)
    _, best = nnls(G, b)
    assert np.all(w.weights >= 0)
    assert np.isclose(w.relative_residual * np.linalg.norm(b), best, rtol=1e-8)


def test_bad_input_is_named(contributions):
    G, b = ecsw.training_system(contributions)
    for tau in (0.0, 1.0, -1e-3):
        with pytest.raises(ValueError, match="tau must lie in"):
            ecsw.nnls_to_tolerance(G, b, tau)
    with pytest.raises(ValueError, match="NaN"):
        ecsw.training_system(np.full((2, 3, 1), np.nan))
    with pytest.raises(ValueError, match="need"):
        ecsw.training_system(np.zeros((2, 3)))
