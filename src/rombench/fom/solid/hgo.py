"""Compressible Holzapfel-Gasser-Ogden (HGO) material in the Abaqus form.

Strain energy (docs/study.md, scene ``torn_spheroid``; [GROM] sec. 2.1)::

    W = C10 (I1b - 3) + (1/D) ((J^2 - 1)/2 - ln J)
        + k1/(2 k2) sum_a [exp(k2 <E_a>^2) - 1],
    E_a = kappa (I1b - 3) + (1 - 3 kappa) (I4b_a - 1),

with the isochoric invariants ``I1b = J^(-2/3) tr C`` and ``I4b_a = J^(-2/3) a_a . C a_a``
of the right Cauchy-Green tensor ``C = F^T F`` and the Macaulay bracket ``<x> = max(x, 0)``
acting on the fibre strain ``E_a``. As in Abaqus the fibres see only the isochoric part of
the deformation (Nolan et al. 2014 discuss the consequences; we keep the Abaqus form
because the paper used Abaqus).

All functions are vectorised over leading axes: ``F`` has shape ``(..., 3, 3)`` and the
reference fibre directions ``fibres`` shape ``(..., n_families, 3)``.

The second Piola-Kirchhoff stress is ``S = 2 dW/dC``::

    S = 2 psi1 G1 + sum_a 2 psi4_a G4_a + J U'(J) C^-1,
    G1 = dI1b/dC = J^(-2/3) (I - I1/3 C^-1),  G4_a = dI4b_a/dC = J^(-2/3) (A_a - I4_a/3 C^-1),
    psi1 = C10 + kappa sum_a f'(E_a),  psi4_a = (1 - 3 kappa) f'(E_a),
    f'(E) = k1 <E> exp(k2 <E>^2),  U'(J) = (J - 1/J)/D,

and the material tangent ``CC = 2 dS/dC = 4 d2W/dC dC``::

    CC/4 = sum_a f''(E_a) g_a (x) g_a + psi1 dG1/dC + sum_a psi4_a dG4_a/dC
           + 1/4 [ (U' + J U'') J C^-1 (x) C^-1 - 2 J U' C^-1 (.) C^-1 ],
    g_a = dE_a/dC = kappa G1 + (1 - 3 kappa) G4_a,
    dG_B/dC = -1/3 J^(-2/3) (B (x) C^-1 + C^-1 (x) B) + 1/9 J^(-2/3) I_B C^-1 (x) C^-1
              + 1/3 J^(-2/3) I_B C^-1 (.) C^-1,

where ``(C^-1 (.) C^-1)_IJKL = (Ci_IK Ci_JL + Ci_IL Ci_JK)/2``, ``f''(E) = k1 H(E) (1 + 2 k2 E^2)
exp(k2 E^2)``. At the kink ``E = 0`` (the undeformed state) the tangent takes the loaded
branch ``H(0) = 1``: it is one of the two one-sided derivatives, and it gives Newton the
fibre stiffness it meets as soon as the wall is stretched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rombench.errors import NonPhysicalStateError

#: Largest k2 E^2 accepted: exp(700) ~ 1e304 is near the float64 limit, and a state that
#: reaches it is a diverged Newton trial, not a tissue state.
MAX_EXPONENT = 700.0


@dataclass(frozen=True)
class HGOParameters:
    """Material constants, units mm / N / MPa (docs/study.md values are the defaults)."""

    C10: float = 0.006
    k1: float = 15.0
    k2: float = 15.0
    D: float = 0.05
    kappa: float = 0.25

    def __post_init__(self) -> None:
        for name in ("C10", "k1", "D"):
            if not getattr(self, name) > 0:
                raise ValueError(f"HGO parameter {name} must be > 0, got {getattr(self, name)}")
        if not self.k2 >= 0:
            raise ValueError(f"HGO parameter k2 must be >= 0, got {self.k2}")
        if not 0 <= self.kappa <= 1 / 3:
            raise ValueError(f"HGO parameter kappa must lie in [0, 1/3], got {self.kappa}")


@dataclass(frozen=True)
class _Kinematics:
    C: np.ndarray
    Ci: np.ndarray
    J: np.ndarray
    I1: np.ndarray
    I4: np.ndarray  # (..., n_families)
    A: np.ndarray  # (..., n_families, 3, 3) structure tensors a (x) a
    Jm: np.ndarray  # J^(-2/3)


def _kinematics(F: np.ndarray, fibres: np.ndarray) -> _Kinematics:
    J = np.linalg.det(F)
    if not np.all(np.isfinite(J)) or np.any(J <= 0):
        bad = np.flatnonzero(~(np.isfinite(J) & (J > 0)))
        raise NonPhysicalStateError(
            f"det F <= 0 or non-finite at {bad.size} points (first flat index {bad[0]}, "
            f"det F = {J.ravel()[bad[0]]:.3e})"
        )
    C = np.einsum("...ki,...kj->...ij", F, F)
    Ci = np.linalg.inv(C)
    Ci = 0.5 * (Ci + np.swapaxes(Ci, -1, -2))
    I1 = np.trace(C, axis1=-2, axis2=-1)
    A = np.einsum("...ai,...aj->...aij", fibres, fibres)
    I4 = np.einsum("...aij,...ij->...a", A, C)
    return _Kinematics(C=C, Ci=Ci, J=J, I1=I1, I4=I4, A=A, Jm=J ** (-2.0 / 3.0))


def _fibre_strain(kin: _Kinematics, mat: HGOParameters) -> np.ndarray:
    """E_a = kappa (I1b - 3) + (1 - 3 kappa) (I4b_a - 1), shape (..., n_families)."""
    I1b = kin.Jm * kin.I1
    I4b = kin.Jm[..., None] * kin.I4
    return mat.kappa * (I1b[..., None] - 3.0) + (1.0 - 3.0 * mat.kappa) * (I4b - 1.0)


def strain_energy(F: np.ndarray, fibres: np.ndarray, mat: HGOParameters) -> np.ndarray:
    """Strain energy density W(F) per unit reference volume (MPa)."""
    kin = _kinematics(F, fibres)
    Ep = np.maximum(_fibre_strain(kin, mat), 0.0)
    if mat.k2 > 0:
        fibre = mat.k1 / (2 * mat.k2) * np.expm1(mat.k2 * Ep**2)
    else:
        fibre = 0.5 * mat.k1 * Ep**2
    J = kin.J
    return (
        mat.C10 * (kin.Jm * kin.I1 - 3.0)
        + ((J**2 - 1.0) / 2.0 - np.log(J)) / mat.D
        + fibre.sum(axis=-1)
    )


def _stress_parts(kin: _Kinematics, mat: HGOParameters):
    I3 = np.eye(3)
    E = _fibre_strain(kin, mat)
    Ep = np.maximum(E, 0.0)
    exponent = mat.k2 * Ep**2
    if np.any(exponent > MAX_EXPONENT):
        raise NonPhysicalStateError(
            f"fibre strain E = {Ep.max():.3g} makes exp(k2 E^2) overflow "
            f"(k2 E^2 = {exponent.max():.3g} > {MAX_EXPONENT})"
        )
    ex = np.exp(exponent)
    df = mat.k1 * Ep * ex  # f'(E_a)
    psi1 = mat.C10 + mat.kappa * df.sum(axis=-1)
    psi4 = (1.0 - 3.0 * mat.kappa) * df
    Jm = kin.Jm[..., None, None]
    G1 = Jm * (I3 - kin.I1[..., None, None] / 3.0 * kin.Ci)
    G4 = Jm[..., None, :, :] * (kin.A - kin.I4[..., None, None] / 3.0 * kin.Ci[..., None, :, :])
    dU = (kin.J - 1.0 / kin.J) / mat.D
    S = (
        2.0 * psi1[..., None, None] * G1
        + 2.0 * np.einsum("...a,...aij->...ij", psi4, G4)
        + (kin.J * dU)[..., None, None] * kin.Ci
    )
    return S, E, ex, psi1, psi4, G1, G4, dU


def second_piola_kirchhoff(F: np.ndarray, fibres: np.ndarray, mat: HGOParameters) -> np.ndarray:
    """S = 2 dW/dC, shape (..., 3, 3)."""
    return _stress_parts(_kinematics(F, fibres), mat)[0]


def _sym_product(X: np.ndarray) -> np.ndarray:
    """(X (.) X)_IJKL = (X_IK X_JL + X_IL X_JK) / 2."""
    return 0.5 * (np.einsum("...ik,...jl->...ijkl", X, X) + np.einsum("...il,...jk->...ijkl", X, X))


def _dG_dC(B: np.ndarray, IB: np.ndarray, kin: _Kinematics, CiCi: np.ndarray, CiSym: np.ndarray):
    """Derivative of G_B = J^(-2/3) (B - I_B/3 C^-1) with respect to C (B constant)."""
    Jm = kin.Jm[..., None, None, None, None]
    IB4 = IB[..., None, None, None, None]
    return Jm * (
        -(
            np.einsum("...ij,...kl->...ijkl", B, kin.Ci)
            + np.einsum("...ij,...kl->...ijkl", kin.Ci, B)
        )
        / 3.0
        + IB4 / 9.0 * CiCi
        + IB4 / 3.0 * CiSym
    )


def stress_and_tangent(
    F: np.ndarray, fibres: np.ndarray, mat: HGOParameters
) -> tuple[np.ndarray, np.ndarray]:
    """Return ``S`` (..., 3, 3) and the material tangent ``CC = 2 dS/dC`` (..., 3, 3, 3, 3)."""
    kin = _kinematics(F, fibres)
    S, E, ex, psi1, psi4, G1, G4, dU = _stress_parts(kin, mat)
    H = (E >= 0.0).astype(float)
    Ep = np.maximum(E, 0.0)
    d2f = mat.k1 * H * (1.0 + 2.0 * mat.k2 * Ep**2) * ex  # f''(E_a)
    g = mat.kappa * G1[..., None, :, :] + (1.0 - 3.0 * mat.kappa) * G4
    CiCi = np.einsum("...ij,...kl->...ijkl", kin.Ci, kin.Ci)
    CiSym = _sym_product(kin.Ci)
    I3 = np.broadcast_to(np.eye(3), kin.C.shape)
    quarter = np.einsum("...a,...aij,...akl->...ijkl", d2f, g, g)
    quarter += psi1[..., None, None, None, None] * _dG_dC(I3, kin.I1, kin, CiCi, CiSym)
    for a in range(kin.A.shape[-3]):
        quarter += psi4[..., a, None, None, None, None] * _dG_dC(
            kin.A[..., a, :, :], kin.I4[..., a], kin, CiCi, CiSym
        )
    J = kin.J[..., None, None, None, None]
    dU4 = dU[..., None, None, None, None]
    d2U = ((1.0 + 1.0 / kin.J**2) / mat.D)[..., None, None, None, None]
    CC = 4.0 * quarter + (dU4 + J * d2U) * J * CiCi - 2.0 * J * dU4 * CiSym
    return S, CC


def first_elasticity(
    F: np.ndarray, fibres: np.ndarray, mat: HGOParameters
) -> tuple[np.ndarray, np.ndarray]:
    """First Piola stress ``P = F S`` and ``AA = dP/dF``, ``AA_iJkL = d_ik S_JL + F_iI CC_IJKL F_kK``."""
    S, CC = stress_and_tangent(F, fibres, mat)
    P = F @ S
    AA = np.einsum("...iI,...IJKL,...kK->...iJkL", F, CC, F, optimize=True)
    AA += np.einsum("ik,...JL->...iJkL", np.eye(3), S)
    return P, AA
