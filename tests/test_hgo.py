"""HGO material (Abaqus form): stress and tangent against finite differences and closed forms."""

import numpy as np
import pytest

from rombench.fom.solid.hgo import (
    HGOParameters,
    NonPhysicalStateError,
    first_elasticity,
    second_piola_kirchhoff,
    strain_energy,
    stress_and_tangent,
)

MAT = HGOParameters()  # docs/study.md constants: C10 0.006, k1 15, k2 15, D 0.05, kappa 0.25


def fibres(beta_deg: float) -> np.ndarray:
    b = np.deg2rad(beta_deg)
    # local (radial, hoop, axial) = (x, y, z) here
    return np.array([[0.0, np.cos(b), np.sin(b)], [0.0, np.cos(b), -np.sin(b)]])


STRETCHES = {
    "uniaxial_hoop": np.diag([1 / np.sqrt(1.2), 1.2, 1 / np.sqrt(1.2)]) * 1.01,
    "uniaxial_axial": np.diag([0.93, 0.93, 1.15]),
    "equibiaxial": np.diag([1 / 1.1**2, 1.1, 1.1]),
    "general": np.eye(3) + np.array([[0.05, 0.1, -0.02], [0.03, 0.12, 0.04], [-0.06, 0.02, 0.08]]),
}


def fd_first_piola(F, a, mat, eps=1e-6):
    P = np.zeros((3, 3))
    for k in range(3):
        for L in range(3):
            d = np.zeros((3, 3))
            d[k, L] = eps
            P[k, L] = (strain_energy(F + d, a, mat) - strain_energy(F - d, a, mat)) / (2 * eps)
    return P


@pytest.mark.parametrize("name", STRETCHES)
@pytest.mark.parametrize("beta", [25.0, 55.0])
def test_stress_is_derivative_of_energy(name, beta):
    F, a = STRETCHES[name], fibres(beta)
    P, _ = first_elasticity(F, a, MAT)
    P_fd = fd_first_piola(F, a, MAT)
    assert np.abs(P - P_fd).max() <= 1e-7 * np.abs(P).max()


@pytest.mark.parametrize("name", STRETCHES)
def test_tangent_is_derivative_of_stress(name):
    F, a, eps = STRETCHES[name], fibres(35.0), 1e-6
    _, AA = first_elasticity(F, a, MAT)
    AA_fd = np.zeros_like(AA)
    for k in range(3):
        for L in range(3):
            d = np.zeros((3, 3))
            d[k, L] = eps
            AA_fd[:, :, k, L] = (
                first_elasticity(F + d, a, MAT)[0] - first_elasticity(F - d, a, MAT)[0]
            ) / (2 * eps)
    assert np.abs(AA - AA_fd).max() <= 1e-7 * np.abs(AA).max()


def test_material_tangent_symmetries_and_dS_dC():
    F, a = STRETCHES["general"], fibres(35.0)
    S, CC = stress_and_tangent(F, a, MAT)
    assert np.allclose(S, S.T, atol=1e-14)
    assert np.allclose(CC, CC.transpose(1, 0, 2, 3))  # minor
    assert np.allclose(CC, CC.transpose(2, 3, 0, 1))  # major (hyperelastic)
    # CC = 2 dS/dC along a symmetric direction dC, with C perturbed through F = C^(1/2)
    C = F.T @ F
    dC = np.array([[0.3, 0.1, 0.0], [0.1, -0.2, 0.05], [0.0, 0.05, 0.1]])
    eps = 1e-6

    def S_of_C(Cm):
        w, V = np.linalg.eigh(Cm)
        return second_piola_kirchhoff(V @ np.diag(np.sqrt(w)) @ V.T, a, MAT)

    dS = (S_of_C(C + eps * dC) - S_of_C(C - eps * dC)) / (2 * eps)
    assert np.allclose(np.einsum("ijkl,kl->ij", CC, dC), 2 * dS, rtol=1e-6, atol=1e-8)


def test_pure_dilatation_leaves_only_the_volumetric_stress():
    for J in (0.9, 1.0, 1.2):
        F = np.eye(3) * J ** (1 / 3)
        P, _ = first_elasticity(F, fibres(35.0), MAT)
        sigma = P @ F.T / J
        assert np.allclose(sigma, (J - 1 / J) / MAT.D * np.eye(3), atol=1e-12)


def test_macaulay_bracket_switches_compressed_fibres_off():
    # axial compression with hoop contraction: both fibre strains E_a < 0
    F = np.diag([1.2, 0.95, 0.9])
    a = fibres(45.0)
    matrix_only = HGOParameters(k1=1e-30)
    assert np.allclose(first_elasticity(F, a, MAT)[0], first_elasticity(F, a, matrix_only)[0])
    # ... while a stretched fibre family stiffens the response
    F = np.diag([0.9, 1.1, 1.0 / 0.99])
    assert (
        np.abs(first_elasticity(F, a, MAT)[0]).max()
        > 10 * np.abs(first_elasticity(F, a, matrix_only)[0]).max()
    )


def test_uniaxial_neo_hookean_limit_against_closed_form():
    """With k1 -> 0 and J = 1 the model is incompressible neo-Hookean: P11 = 2 C10 (l - l^-2)."""
    mat = HGOParameters(k1=1e-30, D=1e-9)
    for lam in (1.1, 1.5):
        F = np.diag([lam, lam**-0.5, lam**-0.5])
        P, _ = first_elasticity(F, fibres(35.0), mat)
        sigma = P @ F.T  # J = 1
        # subtract the lateral (zero-traction) pressure: sigma_11 - sigma_22 is pressure-free
        assert np.isclose(sigma[0, 0] - sigma[1, 1], 2 * mat.C10 * (lam**2 - 1 / lam), rtol=1e-10)


def test_inverted_element_is_refused():
    with pytest.raises(NonPhysicalStateError, match="det F"):
        first_elasticity(np.diag([1.0, 1.0, -0.5]), fibres(35.0), MAT)


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="kappa"):
        HGOParameters(kappa=0.5)
    with pytest.raises(ValueError, match="D"):
        HGOParameters(D=0.0)


def test_overflowing_fibre_exponential_is_refused_not_nan():
    with pytest.raises(NonPhysicalStateError, match="overflow"):
        first_elasticity(np.diag([1.0, 20.0, 1.0]), fibres(0.0), MAT)
