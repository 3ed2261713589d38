"""Compiled (numba) quadrature-point kernels of :mod:`rombench.fom.solid`: same equations.

The numpy functions of :mod:`rombench.fom.solid.hgo` (the HGO law of [GROM] sec. 2.1, in
the Abaqus form) and :mod:`rombench.fom.solid.assembly` are the reference; these loops
evaluate the same stress and tangent and the same element integrals point by point,
without the (points, 3, 3, 3, 3) temporaries of the einsum form (which spent 19
microseconds per quadrature point, two orders of magnitude above its arithmetic). The
tests hold both equal to round-off (``tests/test_solid_kernels.py``).

The material law at one point, collected from the terms of ``hgo.stress_and_tangent``
with ``B = psi1 I + sum_a psi4_a A_a`` and ``I_B = psi1 I1 + sum_a psi4_a I4_a``::

    S  = 2 J^(-2/3) (B - I_B/3 C^-1) + J U'(J) C^-1,
    CC = sum_a 4 f''(E_a) g_a (x) g_a - 4/3 J^(-2/3) (B (x) C^-1 + C^-1 (x) B)
         + [4/9 J^(-2/3) I_B + (U' + J U'') J] C^-1 (x) C^-1
         + [4/3 J^(-2/3) I_B - 2 J U'] C^-1 (.) C^-1,

(``g_a``, ``f''``, ``(.)`` as in :mod:`rombench.fom.solid.hgo`), then ``P = F S`` and
``AA_iJkL = d_ik S_JL + F_iI CC_IJKL F_kK``, formed without ``CC``: pushed forward, each
term of ``CC`` is a product of 3 x 3 tensors (``F C^-1 = F^-T``, ``F B``, ``F g_a``;
``_hgo_point``). The element integrals are those of
:func:`~rombench.fom.solid.assembly.internal_force_elements`,
:func:`~rombench.fom.solid.assembly.material_stiffness_elements` (a cell's stiffness is
one matrix product over its points, ``X[b, (q, L)] T[(q, L), (a, i, k)]``) and
:func:`~rombench.fom.solid.assembly.follower_pressure_elements`; the reduced ones, at the
sampled points of ``rombench.rom.galerkin.PointHyperReducedSystem``, project each
point's contribution onto the basis as it is formed and sum the reduced tangent as one
matrix product over the points.

A state the material law refuses (``det F <= 0`` or not finite, ``k2 E^2`` past
``hgo.MAX_EXPONENT``) sets a status per point; :func:`raise_on_status` turns it into the
reference's ``NonPhysicalStateError``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rombench.errors import NonPhysicalStateError
from rombench.fom.solid.hgo import MAX_EXPONENT, HGOParameters

OK, BAD_JACOBIAN, OVERFLOW = 0, 1, 2
_PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))  # (i, j), i <= j


def material_vector(mat: HGOParameters) -> np.ndarray:
    """The constants in the order the kernels read them: C10, k1, k2, D, kappa."""
    return np.array([mat.C10, mat.k1, mat.k2, mat.D, mat.kappa])


def raise_on_status(status: np.ndarray, J: np.ndarray, E: np.ndarray, k2: float) -> None:
    """``NonPhysicalStateError`` as the numpy reference raises it, from the kernels'
    per-point status, ``det F`` and largest fibre strain (``k2`` the material's)."""
    if not status.any():
        return
    bad = np.flatnonzero(status.ravel() == BAD_JACOBIAN)
    if bad.size:
        raise NonPhysicalStateError(
            f"det F <= 0 or non-finite at {bad.size} points (first flat index {bad[0]}, "
            f"det F = {J.ravel()[bad[0]]:.3e})"
        )
    over = np.flatnonzero(status.ravel() == OVERFLOW)
    if over.size:
        Ep = E.ravel()[over].max()
        raise NonPhysicalStateError(
            f"fibre strain E = {Ep:.3g} makes exp(k2 E^2) overflow "
            f"(k2 E^2 = {k2 * Ep**2:.3g} > {MAX_EXPONENT})"
        )


@njit(cache=True)
def _scratch(n_fam):
    """Work arrays of :func:`_hgo_point`, allocated once per kernel call."""
    return (
        np.empty((3, 3)),  # C
        np.empty((3, 3)),  # C^-1
        np.empty((3, 3)),  # B
        np.empty((3, 3)),  # S
        np.empty((3, 3)),  # H = F C^-1
        np.empty((3, 3)),  # F B
        np.empty((3, 3)),  # S + c2/2 C^-1
        np.empty((3, 3)),  # g_a
        np.empty((n_fam, 3, 3)),  # 2 sqrt(f''_a) F g_a
        np.empty((4, n_fam)),  # I4, E, f', f''
    )


@njit(cache=True, inline="always")
def _hgo_point(F, fibres, m, with_tangent, P, AA, work):
    """P (3, 3) and, with the tangent, AA (3, 3, 3, 3) at one point (module docstring),
    ``work`` from :func:`_scratch`. Returns (status, det F, largest fibre strain)."""
    C, Ci, B, S, H, FB, Sb, g, Fg, scalars = work
    I4, E, df, d2f = scalars[0], scalars[1], scalars[2], scalars[3]
    C10, k1, k2, D, kappa = m[0], m[1], m[2], m[3], m[4]
    J = (
        F[0, 0] * (F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1])
        - F[0, 1] * (F[1, 0] * F[2, 2] - F[1, 2] * F[2, 0])
        + F[0, 2] * (F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0])
    )
    if not (math.isfinite(J) and J > 0.0):
        return BAD_JACOBIAN, J, 0.0
    for i in range(3):
        for j in range(3):
            C[i, j] = F[0, i] * F[0, j] + F[1, i] * F[1, j] + F[2, i] * F[2, j]
    # C^-1: adjugate / det C: symmetric to the last bit for symmetric C
    Ci[0, 0] = C[1, 1] * C[2, 2] - C[1, 2] * C[2, 1]
    Ci[0, 1] = C[0, 2] * C[2, 1] - C[0, 1] * C[2, 2]
    Ci[0, 2] = C[0, 1] * C[1, 2] - C[0, 2] * C[1, 1]
    Ci[1, 1] = C[0, 0] * C[2, 2] - C[0, 2] * C[2, 0]
    Ci[1, 2] = C[0, 2] * C[1, 0] - C[0, 0] * C[1, 2]
    Ci[2, 2] = C[0, 0] * C[1, 1] - C[0, 1] * C[1, 0]
    detC = C[0, 0] * Ci[0, 0] + C[0, 1] * Ci[0, 1] + C[0, 2] * Ci[0, 2]
    for i, j in _PAIRS:
        Ci[i, j] /= detC
        Ci[j, i] = Ci[i, j]
    I1 = C[0, 0] + C[1, 1] + C[2, 2]
    Jm = J ** (-2.0 / 3.0)
    n_fam = fibres.shape[0]
    status, E_max = OK, -np.inf
    for a in range(n_fam):
        s = 0.0
        for i in range(3):
            for j in range(3):
                s += fibres[a, i] * C[i, j] * fibres[a, j]
        I4[a] = s
        E[a] = kappa * (Jm * I1 - 3.0) + (1.0 - 3.0 * kappa) * (Jm * s - 1.0)
        Ep = max(E[a], 0.0)
        E_max = max(E_max, Ep)
        exponent = k2 * Ep * Ep
        if exponent > MAX_EXPONENT:
            status = OVERFLOW
            continue
        ex = math.exp(exponent)
        df[a] = k1 * Ep * ex
        d2f[a] = k1 * (1.0 if E[a] >= 0.0 else 0.0) * (1.0 + 2.0 * k2 * Ep * Ep) * ex
    if status != OK:
        return status, J, E_max
    psi1 = C10
    for a in range(n_fam):
        psi1 += kappa * df[a]
    B[:] = 0.0
    IB = psi1 * I1
    for i in range(3):
        B[i, i] = psi1
    for a in range(n_fam):
        psi4 = (1.0 - 3.0 * kappa) * df[a]
        IB += psi4 * I4[a]
        for i in range(3):
            for j in range(3):
                B[i, j] += psi4 * fibres[a, i] * fibres[a, j]
    dU = (J - 1.0 / J) / D
    for i in range(3):
        for j in range(3):
            S[i, j] = 2.0 * Jm * (B[i, j] - IB / 3.0 * Ci[i, j]) + J * dU * Ci[i, j]
    for i in range(3):
        for j in range(3):
            P[i, j] = F[i, 0] * S[0, j] + F[i, 1] * S[1, j] + F[i, 2] * S[2, j]
    if not with_tangent:
        return OK, J, E_max
    d2U = (1.0 + 1.0 / (J * J)) / D
    c1 = 4.0 / 9.0 * Jm * IB + (dU + J * d2U) * J
    c2 = 4.0 / 3.0 * Jm * IB - 2.0 * J * dU
    c3 = 4.0 / 3.0 * Jm
    # CC pushed forward on its first and third index (module docstring), with
    # H = F C^-1 = F^-T, so that F C^-1 F^T = I:
    #   AA_iJkL = d_ik (S_JL + c2/2 C^-1_JL) + c2/2 H_iL H_kJ + c1 H_iJ H_kL
    #             - c3 (FB_iJ H_kL + H_iJ FB_kL) + sum_a 4 f''(E_a) Fg_a,iJ Fg_a,kL
    # (no fourth-order intermediate: 81 entries of a few products each)
    for i in range(3):
        for j in range(3):
            H[i, j] = F[i, 0] * Ci[0, j] + F[i, 1] * Ci[1, j] + F[i, 2] * Ci[2, j]
            FB[i, j] = F[i, 0] * B[0, j] + F[i, 1] * B[1, j] + F[i, 2] * B[2, j]
            Sb[i, j] = S[i, j] + 0.5 * c2 * Ci[i, j]
    for a in range(n_fam):
        for i in range(3):
            for j in range(3):
                delta = 1.0 if i == j else 0.0
                fa = fibres[a, i] * fibres[a, j]
                g[i, j] = Jm * (
                    kappa * (delta - I1 / 3.0 * Ci[i, j])
                    + (1.0 - 3.0 * kappa) * (fa - I4[a] / 3.0 * Ci[i, j])
                )
        # k1 > 0 (HGOParameters), so f'' >= 0 and 4 f'' g (x) g = (2 sqrt(f'') g)^(x)2
        scale = 2.0 * math.sqrt(d2f[a])
        for i in range(3):
            for j in range(3):
                Fg[a, i, j] = scale * (F[i, 0] * g[0, j] + F[i, 1] * g[1, j] + F[i, 2] * g[2, j])
    for i in range(3):
        for J_ in range(3):
            hiJ, biJ = H[i, J_], FB[i, J_]
            for k in range(3):
                for L in range(3):
                    v = c1 * hiJ * H[k, L] - c3 * (biJ * H[k, L] + hiJ * FB[k, L])
                    v += 0.5 * c2 * H[i, L] * H[k, J_]
                    for a in range(n_fam):
                        v += Fg[a, i, J_] * Fg[a, k, L]
                    if i == k:
                        v += Sb[J_, L]
                    AA[i, J_, k, L] = v
    return OK, J, E_max


@njit(cache=True)
def first_elasticity(F, fibres, m, with_tangent):
    """``P`` (n, 3, 3) and ``AA = dP/dF`` (n, 3, 3, 3, 3; empty without the tangent) at
    deformation gradients ``F`` (n, 3, 3) with fibres (n, n_families, 3) and constants
    ``m`` (:func:`material_vector`), and per point the status, det F and largest fibre
    strain (:func:`raise_on_status`). ``hgo.first_elasticity`` is the reference."""
    n = F.shape[0]
    P = np.empty((n, 3, 3))
    AA = np.empty((n if with_tangent else 0, 3, 3, 3, 3))
    scratch = np.empty((3, 3, 3, 3))
    work = _scratch(fibres.shape[1])
    status = np.zeros(n, dtype=np.int64)
    J = np.empty(n)
    E = np.empty(n)
    for g in range(n):
        out = AA[g] if with_tangent else scratch
        status[g], J[g], E[g] = _hgo_point(F[g], fibres[g], m, with_tangent, P[g], out, work)
    return P, AA, status, J, E


@njit(cache=True)
def element_forces_and_tangents(u, cells, dNdX, wdetJ, fibres, m, with_tangent):
    """Per cell, ``f_e = int P : grad_X N_a dV`` (n, nn*3) and, with the tangent,
    ``K_e = int dN_a/dX_J AA_iJkL dN_b/dX_L dV`` (n, nn*3, nn*3; empty without it), at
    ``F = I + grad_X u`` on the cells ``cells`` (n, nn) with their ``dNdX`` (n, nq, nn, 3),
    ``wdetJ`` (n, nq) and ``fibres`` (n, nq, n_families, 3); then the status, det F and
    largest fibre strain per point (:func:`raise_on_status`)."""
    n, nq, nn, _ = dNdX.shape
    fe = np.zeros((n, nn * 3))
    Ke = np.empty((n if with_tangent else 0, nn * 3, nn * 3))
    status = np.zeros((n, nq), dtype=np.int64)
    Jq = np.empty((n, nq))
    Eq = np.empty((n, nq))
    F = np.empty((3, 3))
    P = np.empty((3, 3))
    AA = np.empty((3, 3, 3, 3))
    # K_e[(a, i), (b, k)] = sum_(q, L) X[b, (q, L)] T[(q, L), (a, i, k)] with
    # T[(q, L), (a, i, k)] = w dN_a/dX_J AA_iJkL and X[b, (q, L)] = dN_b/dX_L: one matrix
    # product per cell, its inner loops over (i, k) contiguous
    T = np.empty((nq * 3, nn * 9))
    X = np.empty((nn, nq * 3))
    AAr = np.empty((3, 3, 9))  # AAr[L, J, (i, k)] = AA_iJkL
    ue = np.empty((nn, 3))
    work = _scratch(fibres.shape[2])
    for e in range(n):
        for a in range(nn):
            for i in range(3):
                ue[a, i] = u[3 * cells[e, a] + i]
        for q in range(nq):
            for i in range(3):
                for J_ in range(3):
                    s = 1.0 if i == J_ else 0.0
                    for a in range(nn):
                        s += ue[a, i] * dNdX[e, q, a, J_]
                    F[i, J_] = s
            status[e, q], Jq[e, q], Eq[e, q] = _hgo_point(
                F, fibres[e, q], m, with_tangent, P, AA, work
            )
            if status[e, q] != OK:
                continue
            w = wdetJ[e, q]
            for a in range(nn):
                for i in range(3):
                    s = 0.0
                    for J_ in range(3):
                        s += P[i, J_] * dNdX[e, q, a, J_]
                    fe[e, 3 * a + i] += w * s
            if not with_tangent:
                continue
            for L in range(3):
                for J_ in range(3):
                    for i in range(3):
                        for k in range(3):
                            AAr[L, J_, 3 * i + k] = AA[i, J_, k, L]
            for L in range(3):
                row = 3 * q + L
                for a in range(nn):
                    x0, x1, x2 = w * dNdX[e, q, a, 0], w * dNdX[e, q, a, 1], w * dNdX[e, q, a, 2]
                    for c in range(9):
                        T[row, 9 * a + c] = (
                            x0 * AAr[L, 0, c] + x1 * AAr[L, 1, c] + x2 * AAr[L, 2, c]
                        )
                for b in range(nn):
                    X[b, row] = dNdX[e, q, b, L]
        if not with_tangent:
            continue
        K = X @ T  # K[b, (a, i, k)]
        for a in range(nn):
            for i in range(3):
                for b in range(nn):
                    for k in range(3):
                        Ke[e, 3 * a + i, 3 * b + k] = K[b, 9 * a + 3 * i + k]
    return fe, Ke, status, Jq, Eq


@njit(cache=True)
def follower_pressure(x, face_values, face_dxi, pw, with_stiffness):
    """Nodal forces ``f_a = int N_a (x_xi x x_eta)`` (n, nn*3) of the faces whose cells'
    current nodes are ``x`` (n, nn, 3), ``pw`` the pressure times the face rule's weights,
    and with the stiffness ``df_a/du_b = int N_a (N_b,eta [x_xi]_x - N_b,xi [x_eta]_x)``
    (n, nn*3, nn*3): ``assembly.follower_pressure_elements`` is the reference."""
    n, nn, _ = x.shape
    nq = face_values.shape[0]
    force = np.zeros((n, nn * 3))
    K = np.empty((n if with_stiffness else 0, nn * 3, nn * 3))
    t1 = np.empty(3)
    t2 = np.empty(3)
    NT = np.ascontiguousarray(face_values.T)  # (nn, nq)
    # M[q, (i, b, k)] = pw (N_b,eta [x_xi]_ik - N_b,xi [x_eta]_ik), so that
    # K[(a, i), (b, k)] = sum_q N_a(q) M[q, (i, b, k)]: one matrix product per face
    M = np.zeros((nq, 9 * nn))
    for f in range(n):
        for q in range(nq):
            for i in range(3):
                s1 = 0.0
                s2 = 0.0
                for a in range(nn):
                    s1 += face_dxi[q, a, 0] * x[f, a, i]
                    s2 += face_dxi[q, a, 1] * x[f, a, i]
                t1[i], t2[i] = s1, s2
            nda0 = (t1[1] * t2[2] - t1[2] * t2[1]) * pw[q]
            nda1 = (t1[2] * t2[0] - t1[0] * t2[2]) * pw[q]
            nda2 = (t1[0] * t2[1] - t1[1] * t2[0]) * pw[q]
            for a in range(nn):
                Na = face_values[q, a]
                force[f, 3 * a] += Na * nda0
                force[f, 3 * a + 1] += Na * nda1
                force[f, 3 * a + 2] += Na * nda2
            if not with_stiffness:
                continue
            row = 3 * nn
            for b in range(nn):
                ce = pw[q] * face_dxi[q, b, 1]
                cx = pw[q] * face_dxi[q, b, 0]
                # [v]_x = [[0, -v2, v1], [v2, 0, -v0], [-v1, v0, 0]]; the diagonal stays 0
                M[q, 3 * b + 1] = -ce * t1[2] + cx * t2[2]
                M[q, 3 * b + 2] = ce * t1[1] - cx * t2[1]
                M[q, row + 3 * b] = ce * t1[2] - cx * t2[2]
                M[q, row + 3 * b + 2] = -ce * t1[0] + cx * t2[0]
                M[q, 2 * row + 3 * b] = -ce * t1[1] + cx * t2[1]
                M[q, 2 * row + 3 * b + 1] = ce * t1[0] - cx * t2[0]
        if with_stiffness:
            K[f] = (NT @ M).reshape(nn * 3, nn * 3)
    return force, K


@njit(cache=True)
def reduced_point_terms(q, G, wG, fibres, m):
    """The internal virtual work of sampled quadrature points in reduced coordinates
    (``rombench.rom.galerkin.PointHyperReducedSystem``): with ``F_g = I + G_g q``,

        r = sum_g wG_g^T P(F_g)  (l,),    k = sum_g wG_g^T AA(F_g) G_g  (l, l),

    ``G`` (n, 9, l) the points' ``dF/dq`` with the row ``3 i + J`` for ``F_iJ`` (the mode
    index innermost, so that every loop over the modes runs along memory), ``wG`` the same
    times their weights and volumes, ``fibres`` (n, n_families, 3). Then the status,
    det F and largest fibre strain per point (:func:`raise_on_status`). ``F`` of all the
    points is one matrix-vector product, ``k`` one matrix product ``Z^T G`` over the
    stacked ``Z_g = AA_g^T wG_g`` (9, l); no full-size vector is formed."""
    n, l = G.shape[0], G.shape[2]
    Fall = (G.reshape(n * 9, l) @ q).reshape(n, 3, 3)
    r = np.zeros(l)
    Z = np.zeros((n, 9, l))
    status = np.zeros(n, dtype=np.int64)
    J = np.empty(n)
    E = np.empty(n)
    F = np.empty((3, 3))
    P = np.empty((3, 3))
    AA = np.empty((3, 3, 3, 3))
    work = _scratch(fibres.shape[1])
    for g in range(n):
        for i in range(3):
            for J_ in range(3):
                F[i, J_] = Fall[g, i, J_] + (1.0 if i == J_ else 0.0)
        status[g], J[g], E[g] = _hgo_point(F, fibres[g], m, True, P, AA, work)
        if status[g] != OK:
            continue
        AA9 = AA.reshape(9, 9)
        P9 = P.reshape(9)
        for iJ in range(9):
            p = P9[iJ]
            for c in range(l):
                r[c] += p * wG[g, iJ, c]
        for iJ in range(9):
            for kL in range(9):
                a = AA9[iJ, kL]
                for c in range(l):
                    Z[g, kL, c] += a * wG[g, iJ, c]
    k = Z.reshape(n * 9, l).T @ G.reshape(n * 9, l)
    return r, k, status, J, E
