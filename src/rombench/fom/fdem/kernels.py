"""Compiled (numba) element and joint forces of :mod:`rombench.fom.fdem`: same formulas.

The numpy functions in :mod:`rombench.fom.fdem` are the reference; these loops compute the
same forces without temporaries (the paper-size rock has 16200 triangles and 24000 joints,
stepped some 10^5 times). The tests check both agree to round-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from rombench.fom.fdem.laws import CONTACT_DAMPING, MUNJIZA_ABC, z_integral

_A, _B, _C = MUNJIZA_ABC


_K1 = (_A + _B - 1.0) / (_A + _B)
_K2 = (_A + _C * _B) / ((_A + _B) * (1.0 - _A - _B))
assert _C == 6.0  # (1 - D)^c is expanded below


@njit(cache=True, inline="always")
def _z(D):
    if D <= 0.0:
        return 1.0  # z(0) = 1 (to round-off in the closed form)
    D = min(D, 1.0)
    u = 1.0 - D
    u2 = u * u
    return (1.0 - _K1 * math.exp(D * _K2)) * (_A * u + _B * u2 * u2 * u2)


@njit(cache=True, inline="always")
def _normal_stress(r, z, ft):
    """Joint normal stress at relative opening ``r = o / o_p`` with softening ``z``."""
    if r < 0.0:
        return 2.0 * r * ft
    if r <= 1.0:
        return (2.0 * r - r * r) * z * ft
    return z * ft


@njit(cache=True, inline="always")
def _times_dm_inv(x, i0, i1, i2, D):
    """``Ds Dm^-1`` of the triangle's edge matrix of ``x`` (positions: F; velocities: dF/dt)."""
    a00 = x[i1, 0] - x[i0, 0]
    a10 = x[i1, 1] - x[i0, 1]
    a01 = x[i2, 0] - x[i0, 0]
    a11 = x[i2, 1] - x[i0, 1]
    return (
        a00 * D[0, 0] + a01 * D[1, 0],
        a00 * D[0, 1] + a01 * D[1, 1],
        a10 * D[0, 0] + a11 * D[1, 0],
        a10 * D[0, 1] + a11 * D[1, 1],
    )


@njit(cache=True, inline="always")
def _add_nodal_forces(P00, P01, P10, P11, D, area, i0, i1, i2, f):
    """Add the nodal forces of stress ``P``: ``H = -A0 P Dm^-T``, its columns on nodes 1
    and 2, node 0 balancing them."""
    H00 = -area * (P00 * D[0, 0] + P01 * D[0, 1])
    H10 = -area * (P10 * D[0, 0] + P11 * D[0, 1])
    H01 = -area * (P00 * D[1, 0] + P01 * D[1, 1])
    H11 = -area * (P10 * D[1, 0] + P11 * D[1, 1])
    f[i1, 0] += H00
    f[i1, 1] += H10
    f[i2, 0] += H01
    f[i2, 1] += H11
    f[i0, 0] -= H00 + H01
    f[i0, 1] -= H10 + H11


@njit(cache=True)
def element_forces(x, Dm_inv, area0, lam, mu, f):
    """Neo-Hookean forces of every triangle into ``f``; returns the index of the first
    inverted triangle, or -1."""
    nt = area0.shape[0]
    for e in range(nt):
        i0, i1, i2 = 3 * e, 3 * e + 1, 3 * e + 2
        D = Dm_inv[e]
        F00, F01, F10, F11 = _times_dm_inv(x, i0, i1, i2, D)
        J = F00 * F11 - F01 * F10
        if not (J > 0.0):
            return e
        # neo-Hookean: P = mu (F - F^-T) + lambda ln(J) F^-T, F^-T = [[F11, -F10], [-F01, F00]] / J
        c = lam * math.log(J)
        G00, G01, G10, G11 = F11 / J, -F10 / J, -F01 / J, F00 / J
        P00 = mu * (F00 - G00) + c * G00
        P01 = mu * (F01 - G01) + c * G01
        P10 = mu * (F10 - G10) + c * G10
        P11 = mu * (F11 - G11) + c * G11
        _add_nodal_forces(P00, P01, P10, P11, D, area0[e], i0, i1, i2, f)
    return -1


@njit(cache=True)
def damping_forces(x, v, Dm_inv, area0, eta, f):
    """The viscous element forces of rombench.fom.fdem.damping_forces into ``f``."""
    nt = area0.shape[0]
    for e in range(nt):
        i0, i1, i2 = 3 * e, 3 * e + 1, 3 * e + 2
        D = Dm_inv[e]
        F00, F01, F10, F11 = _times_dm_inv(x, i0, i1, i2, D)
        G00, G01, G10, G11 = _times_dm_inv(v, i0, i1, i2, D)  # dF/dt
        J = F00 * F11 - F01 * F10
        I00, I01, I10, I11 = F11 / J, -F01 / J, -F10 / J, F00 / J  # F^-1
        L00 = G00 * I00 + G01 * I10
        L01 = G00 * I01 + G01 * I11
        L10 = G10 * I00 + G11 * I10
        L11 = G10 * I01 + G11 * I11
        s00 = eta[e] * L00
        s11 = eta[e] * L11
        s01 = 0.5 * eta[e] * (L01 + L10)
        # P = J sigma F^-T
        P00 = J * (s00 * I00 + s01 * I01)
        P01 = J * (s00 * I10 + s01 * I11)
        P10 = J * (s01 * I00 + s11 * I01)
        P11 = J * (s01 * I10 + s11 * I11)
        _add_nodal_forces(P00, P01, P10, P11, D, area0[e], i0, i1, i2, f)


@njit(cache=True, inline="always")
def _branch_energy(r):
    """As rombench.fom.fdem.laws._branch_energy."""
    return r * r - r * r * r / 3.0 if r <= 1.0 else r - 1.0 / 3.0


@njit(cache=True, inline="always")
def _joint_energy(D, r, q, ft, op, fs, sp):
    """The joint potential of rombench.fom.fdem.laws.joint_state at damage ``D``."""
    if D >= 1.0:
        return 0.0
    z = _z(D)
    rc = min(r, 0.0)
    return (
        ft * op * rc * rc
        + z * ft * op * _branch_energy(max(r, 0.0))
        + z * fs * sp * _branch_energy(q)
    )


@njit(cache=True)
def joint_forces(x, joints, h, sign, damage, pen, ft, cohesion, tan_phi, gf, factor, breakable, f):
    """Joint tractions times half the edge length at both ends, into ``f``; updates
    ``damage`` in place (breakable joints) and returns the energy that dissipated
    (rombench.fom.fdem.laws.joint_state)."""
    nj = joints.shape[0]
    dissipated = 0.0
    for j in range(nj):
        a1, b1, a2, b2 = joints[j, 0], joints[j, 1], joints[j, 2], joints[j, 3]
        xa0 = 0.5 * (x[a1, 0] + x[a2, 0])
        xa1 = 0.5 * (x[a1, 1] + x[a2, 1])
        dx0 = 0.5 * (x[b1, 0] + x[b2, 0]) - xa0
        dx1 = 0.5 * (x[b1, 1] + x[b2, 1]) - xa1
        L = math.sqrt(dx0 * dx0 + dx1 * dx1)
        t0, t1 = dx0 / L, dx1 / L
        n0, n1 = -sign[j] * t1, sign[j] * t0
        for end in range(2):
            p1 = a1 if end == 0 else b1
            p2 = a2 if end == 0 else b2
            d0 = x[p2, 0] - x[p1, 0]
            d1 = x[p2, 1] - x[p1, 1]
            o = d0 * n0 + d1 * n1
            s = d0 * t0 + d1 * t1
            if breakable:
                op = 2.0 * h[j] * ft / pen
                ot = max(2.0 * op, factor * gf / ft)
                r = o / op
                D_old = damage[j, end]
                sigma = _normal_stress(r, _z(D_old), ft)
                fs = cohesion - sigma * tan_phi if sigma < 0.0 else cohesion
                sp = 2.0 * h[j] * fs / pen
                st = max(2.0 * sp, factor * gf / fs)
                dn = max((o - op) / ot, 0.0)
                ds = max((abs(s) - sp) / st, 0.0)
                D = min(max(D_old, math.sqrt(dn * dn + ds * ds)), 1.0)
                damage[j, end] = D
                z = _z(D)
                q = abs(s) / sp
                tau = (2.0 * q - q * q if q <= 1.0 else 1.0) * z * fs
                if s < 0.0:
                    tau = -tau
                elif s == 0.0:
                    tau = 0.0
                sigma = _normal_stress(r, z, ft)
                if D > D_old:
                    e_old = _joint_energy(D_old, r, q, ft, op, fs, sp)
                    e_new = _joint_energy(D, r, q, ft, op, fs, sp)
                    dissipated += 0.5 * L * (e_old - e_new)
                if D >= 1.0:  # broken: the fragment contact takes over
                    sigma = 0.0
                    tau = 0.0
            else:
                k = pen / h[j]
                sigma, tau = k * o, k * s
            w = 0.5 * L
            T0 = (sigma * n0 + tau * t0) * w
            T1 = (sigma * n1 + tau * t1) * w
            f[p1, 0] += T0
            f[p1, 1] += T1
            f[p2, 0] -= T0
            f[p2, 1] -= T1
    return dissipated


def forces(solid, x: np.ndarray, v: np.ndarray | None = None) -> tuple[np.ndarray, int, np.ndarray]:
    """Element, joint, (with ``solid.contact``) fragment-contact and (with velocities)
    element-damping forces of ``solid`` at ``x``, the first inverted triangle, and the
    contact dashpots' and the damping's parts of the forces; adds the joints'
    dissipation to ``solid.fracture_dissipated``."""
    f = np.zeros_like(x)
    f_dash = np.zeros_like(x)
    f_damp = np.zeros_like(x)
    lam, mu = solid.material.lame
    bad = element_forces(x, solid.Dm_inv, solid.area0, lam, mu, f)
    if v is not None and solid.material.damping_ratio > 0 and bad < 0:
        damping_forces(x, v, solid.Dm_inv, solid.area0, solid.element_viscosity, f_damp)
        f += f_damp
    law = solid.law
    factor = 3.0 if law.softening == "published" else 1.0 / z_integral()
    solid.fracture_dissipated += joint_forces(
        x,
        solid.joints,
        solid.joint_h,
        solid.joint_sign,
        solid.damage,
        law.penalty,
        law.tensile_strength,
        law.cohesion,
        math.tan(math.radians(law.friction_angle_deg)),
        law.fracture_energy,
        factor,
        solid.breakable,
        f,
    )
    if solid.contact:
        contact_terms(solid, x, v, f, f_dash)
    return f, bad, f_dash, f_damp


def contact_terms(solid, x: np.ndarray, v: np.ndarray | None, f: np.ndarray, f_dash) -> float:
    """Add the fragment contact's forces to ``f`` and their dashpot part to ``f_dash``;
    returns its potential energy."""
    damping = 0.0 if v is None else CONTACT_DAMPING
    start, tri = contact_list(solid, x)
    return contact_from_candidates(
        x,
        np.zeros_like(x) if v is None else v,
        solid.mass,
        start,
        tri,
        solid.law.penalty,
        damping,
        f,
        f_dash,
    )


#: Skin of the contact's Verlet list, in median triangle sizes: the list is rebuilt once a
#: node has moved by half of it (a few solid sub-steps of a km/s fragment).
CONTACT_SKIN = 0.25


@dataclass
class ContactList:
    """Verlet list of the fragment contact: node -> candidate triangles (CSR), built at
    ``x_ref`` with bounding boxes grown by ``skin``."""

    x_ref: np.ndarray
    skin: float
    start: np.ndarray
    triangle: np.ndarray


def contact_list(solid, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The contact candidates at ``x``: the stored list while no node has moved by
    ``skin / 2`` since it was built, else a new one (``solid.contact_builds`` counts them).

    Every contact in the binned bulk is then among the candidates: a node inside triangle
    ``t`` now was, at the build, inside ``t``'s box grown by ``skin`` (each coordinate of
    the node and of the box moved by less than ``skin / 2``). A node outside the bulk at
    the build has no candidates until the next one (the search this list replaced skipped
    such nodes at every step)."""
    cl = solid.contact_list
    if cl is None or cl.x_ref.shape != x.shape or max_displacement(x, cl.x_ref) >= 0.5 * cl.skin:
        start, tri, skin = contact_candidates(x, solid.touching, CONTACT_SKIN)
        cl = solid.contact_list = ContactList(x.copy(), skin, start, tri)
        solid.contact_builds += 1
    return cl.start, cl.triangle


@njit(cache=True)
def max_displacement(x, x_ref):
    """Largest coordinate change of any node."""
    m = 0.0
    for i in range(x.shape[0]):
        m = max(m, abs(x[i, 0] - x_ref[i, 0]), abs(x[i, 1] - x_ref[i, 1]))
    return m


@njit(cache=True)
def contact_candidates(x, touching, skin_factor):
    """Verlet list of the node-to-triangle contact of rombench.fom.fdem.contact_forces:
    for every node, the triangles, neither its own nor sharing a mesh vertex with it, whose
    bounding box grown by the skin (``skin_factor`` median triangle sizes) contains it.

    Broad phase: the grown boxes binned on a square lattice (bins of the median grown box's
    size, at most about 4 per triangle) over the median-centred bulk (triangles far
    outside, e.g. fragments that left the gas box, are skipped); each node tests the
    triangles of its bin. Returns (start, triangle) in CSR form and the skin.
    """
    nt = x.shape[0] // 3
    lo = np.empty((nt, 2))
    hi = np.empty((nt, 2))
    extent = np.empty(nt)
    for t in range(nt):
        for d in range(2):
            a, b, c = x[3 * t, d], x[3 * t + 1, d], x[3 * t + 2, d]
            lo[t, d] = min(a, b, c)
            hi[t, d] = max(a, b, c)
        extent[t] = max(hi[t, 0] - lo[t, 0], hi[t, 1] - lo[t, 1])
    size = np.median(extent)
    skin = skin_factor * size
    lo -= skin
    hi += skin
    size += 2.0 * skin
    cx = np.median(0.5 * (lo[:, 0] + hi[:, 0]))
    cy = np.median(0.5 * (lo[:, 1] + hi[:, 1]))
    # the bulk: twice the distance from the median centre that holds 98 % of the triangles
    ext = np.sort(
        np.maximum(
            np.abs(0.5 * (lo[:, 0] + hi[:, 0]) - cx), np.abs(0.5 * (lo[:, 1] + hi[:, 1]) - cy)
        )
    )
    span = 2.0 * ext[min(nt - 1, int(0.98 * nt))] + 2.0 * size
    # bins of the median grown box's size (a larger triangle sits in every bin its box
    # touches), at most about 4 per triangle
    n_bins = max(1, min(int(2.0 * span / size), int(2.0 * math.sqrt(nt)) + 1))
    h = 2.0 * span / n_bins
    x0, y0 = cx - span, cy - span
    # count, then fill the bins (CSR): pass 0 counts, pass 1 places
    bin_start = np.zeros(n_bins * n_bins + 1, np.int64)
    members = np.empty(0, np.int64)
    fill = bin_start[:-1]
    for fill_pass in range(2):
        if fill_pass == 1:
            bin_start[1:] = np.cumsum(bin_start[1:])
            fill = bin_start[:-1].copy()
            members = np.empty(bin_start[-1], np.int64)
        for t in range(nt):
            i0, i1 = int((lo[t, 0] - x0) / h), int((hi[t, 0] - x0) / h)
            j0, j1 = int((lo[t, 1] - y0) / h), int((hi[t, 1] - y0) / h)
            if i1 < 0 or j1 < 0 or i0 >= n_bins or j0 >= n_bins:
                continue
            for j in range(max(j0, 0), min(j1, n_bins - 1) + 1):
                for i in range(max(i0, 0), min(i1, n_bins - 1) + 1):
                    b = j * n_bins + i
                    if fill_pass == 0:
                        bin_start[b + 1] += 1
                    else:
                        members[fill[b]] = t
                        fill[b] += 1
    # the nodes' candidates, in one pass into room for every member of their bins
    node_bin = np.full(3 * nt, -1, np.int64)
    room = 0
    for node in range(3 * nt):
        px, py = x[node, 0], x[node, 1]
        i, j = int((px - x0) / h), int((py - y0) / h)
        if px >= x0 and py >= y0 and i < n_bins and j < n_bins:
            node_bin[node] = j * n_bins + i
            room += bin_start[node_bin[node] + 1] - bin_start[node_bin[node]]
    start = np.zeros(3 * nt + 1, np.int64)
    triangle = np.empty(room, np.int64)
    n = 0
    for node in range(3 * nt):
        b = node_bin[node]
        if b >= 0:
            px, py = x[node, 0], x[node, 1]
            own = node // 3
            for k in range(bin_start[b], bin_start[b + 1]):
                t = members[k]
                if t == own or px <= lo[t, 0] or px >= hi[t, 0] or py <= lo[t, 1] or py >= hi[t, 1]:
                    continue
                skip = False  # a triangle sharing a vertex with the node's own never contacts
                for q in range(touching.shape[1]):
                    if touching[own, q] == t:
                        skip = True
                if not skip:
                    triangle[n] = t
                    n += 1
        start[node + 1] = n
    triangle = triangle[:n].copy()
    return start, triangle, skin


@njit(cache=True)
def contact_from_candidates(x, v, mass, start, triangle, penalty, damping, f, f_dash):
    """Add the node-to-edge contact of rombench.fom.fdem.contact to ``f`` (its dashpot
    part also to ``f_dash``), each node tested against its candidates
    (:func:`contact_candidates`); returns the contact's potential energy."""
    energy = 0.0
    for node in range(x.shape[0]):
        px, py = x[node, 0], x[node, 1]
        for k in range(start[node], start[node + 1]):
            t = triangle[k]
            ax, ay = x[3 * t, 0], x[3 * t, 1]
            e1x, e1y = x[3 * t + 1, 0] - ax, x[3 * t + 1, 1] - ay
            e2x, e2y = x[3 * t + 2, 0] - ax, x[3 * t + 2, 1] - ay
            det = e1x * e2y - e1y * e2x
            l1 = ((px - ax) * e2y - (py - ay) * e2x) / det
            l2 = (e1x * (py - ay) - e1y * (px - ax)) / det
            l0 = 1.0 - l1 - l2
            if l0 <= 0.0 or l1 <= 0.0 or l2 <= 0.0:
                continue
            area2 = abs(det)
            best, bi = 1e300, 0
            for e in range(3):  # edge e runs from node e to e + 1, opposite node e + 2
                qx = x[3 * t + (e + 1) % 3, 0] - x[3 * t + e, 0]
                qy = x[3 * t + (e + 1) % 3, 1] - x[3 * t + e, 1]
                ln = math.sqrt(qx * qx + qy * qy)
                lam = l0 if (e + 2) % 3 == 0 else (l1 if (e + 2) % 3 == 1 else l2)
                depth = lam * area2 / ln
                if depth < best:
                    best, bi = depth, e
            a = 3 * t + bi
            b = 3 * t + (bi + 1) % 3
            qx = x[b, 0] - x[a, 0]
            qy = x[b, 1] - x[a, 1]
            ln = math.sqrt(qx * qx + qy * qy)
            tx, ty = qx / ln, qy / ln
            nx, ny = -ty, tx  # inward
            s = ((px - x[a, 0]) * tx + (py - x[a, 1]) * ty) / ln
            fn = penalty * best
            energy += 0.5 * penalty * best * best
            if damping > 0.0:
                wx = v[node, 0] - (1.0 - s) * v[a, 0] - s * v[b, 0]
                wy = v[node, 1] - (1.0 - s) * v[a, 1] - s * v[b, 1]
                rate = wx * nx + wy * ny
                c = 2.0 * damping * math.sqrt(penalty * mass[node])
                fd = max(fn + c * rate, 0.0)
                gx, gy = (fd - fn) * nx, (fd - fn) * ny
                f_dash[node, 0] -= gx
                f_dash[node, 1] -= gy
                f_dash[a, 0] += (1.0 - s) * gx
                f_dash[a, 1] += (1.0 - s) * gy
                f_dash[b, 0] += s * gx
                f_dash[b, 1] += s * gy
                fn = fd
            fx, fy = fn * nx, fn * ny
            f[node, 0] -= fx
            f[node, 1] -= fy
            f[a, 0] += (1.0 - s) * fx
            f[a, 1] += (1.0 - s) * fy
            f[b, 0] += s * fx
            f[b, 1] += s * fy
    return energy


# ----------------------------------------------------------------------------- coverage


@njit(cache=True)
def coverage_samples(x, x0, y0, ds_x, ds_y, nsx, nsy, margin):
    """Covered samples of the fine lattice: (sample index, triangle, 3 weights), the lowest
    triangle index winning where two overlap; a sample within ``margin`` of a triangle
    counts as in it (same rules as rombench.fom.coupling.immersed.coverage)."""
    nt = x.shape[0] // 3
    owner = np.full(nsx * nsy, -1, np.int64)
    wts = np.empty((nsx * nsy, 3))
    for t in range(nt):
        px0, py0 = x[3 * t, 0], x[3 * t, 1]
        e1x, e1y = x[3 * t + 1, 0] - px0, x[3 * t + 1, 1] - py0
        e2x, e2y = x[3 * t + 2, 0] - px0, x[3 * t + 2, 1] - py0
        det = e1x * e2y - e1y * e2x
        # barycentric l_i >= -tol_i puts a point up to ``margin`` beyond the edge opposite i
        tol0 = margin * math.hypot(e2x - e1x, e2y - e1y) / abs(det)
        tol1 = margin * math.hypot(e2x, e2y) / abs(det)
        tol2 = margin * math.hypot(e1x, e1y) / abs(det)
        xmin = min(px0, px0 + e1x, px0 + e2x) - margin
        xmax = max(px0, px0 + e1x, px0 + e2x) + margin
        ymin = min(py0, py0 + e1y, py0 + e2y) - margin
        ymax = max(py0, py0 + e1y, py0 + e2y) + margin
        p_lo = max(math.ceil((xmin - x0) / ds_x - 0.5), 0)
        p_hi = min(math.floor((xmax - x0) / ds_x - 0.5), nsx - 1)
        q_lo = max(math.ceil((ymin - y0) / ds_y - 0.5), 0)
        q_hi = min(math.floor((ymax - y0) / ds_y - 0.5), nsy - 1)
        for q in range(q_lo, q_hi + 1):
            py = y0 + (q + 0.5) * ds_y - py0
            for p in range(p_lo, p_hi + 1):
                idx = q * nsx + p
                if owner[idx] >= 0:  # triangles run in order: the lower index keeps it
                    continue
                px = x0 + (p + 0.5) * ds_x - px0
                l1 = (px * e2y - py * e2x) / det
                l2 = (e1x * py - e1y * px) / det
                l0 = 1.0 - l1 - l2
                if l1 >= -tol1 and l2 >= -tol2 and l0 >= -tol0:
                    owner[idx] = t
                    w0, w1, w2 = max(l0, 0.0), max(l1, 0.0), max(l2, 0.0)
                    wsum = w0 + w1 + w2
                    wts[idx, 0] = w0 / wsum
                    wts[idx, 1] = w1 / wsum
                    wts[idx, 2] = w2 / wsum
    sel = np.flatnonzero(owner >= 0)
    return sel, owner[sel], wts[sel]


@njit(cache=True)
def sample_velocity_sum(cell, triangle, weights, v, n_cells):
    """Sum over each cell's covered samples of the interpolated solid velocity (n_cells, 2)."""
    out = np.zeros((n_cells, 2))
    for k in range(cell.shape[0]):
        t = triangle[k]
        for d in range(2):
            out[cell[k], d] += (
                weights[k, 0] * v[3 * t, d]
                + weights[k, 1] * v[3 * t + 1, d]
                + weights[k, 2] * v[3 * t + 2, d]
            )
    return out


@njit(cache=True)
def distribute_samples(cell, triangle, weights, count, impulse, n_nodes):
    """Nodal impulses from per-cell impulses (2, n_cells), split equally over samples."""
    out = np.zeros((n_nodes, 2))
    for k in range(cell.shape[0]):
        c = cell[k]
        t = triangle[k]
        for d in range(2):
            share = impulse[d, c] / count[c]
            for a in range(3):
                out[3 * t + a, d] += weights[k, a] * share
    return out
