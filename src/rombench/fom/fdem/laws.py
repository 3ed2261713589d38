"""The FEMDEM interaction laws: Munjiza's joint (combined single and smeared crack)
model and the contact dashpot constant ([NIROM] sec. 2.4, eq. 12; Munjiza, "The combined
finite-discrete element method", 2004, ch. 7). The numpy reference
(:mod:`rombench.fom.fdem.body`) and the compiled kernels
(:mod:`rombench.fom.fdem.kernels`) both read them from here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.integrate import quad

SOFTENING = ("calibrated", "published")
MUNJIZA_ABC = (0.63, 1.8, 6.0)


@dataclass(frozen=True)
class JointLaw:
    """Joint constitutive parameters (Pa, m, J/m^2, degrees)."""

    penalty: float
    tensile_strength: float
    cohesion: float
    friction_angle_deg: float
    fracture_energy: float
    softening: str = "calibrated"

    def __post_init__(self) -> None:
        if self.softening not in SOFTENING:
            raise ValueError(f"softening must be one of {SOFTENING}, got {self.softening!r}")
        if min(self.penalty, self.tensile_strength, self.cohesion, self.fracture_energy) <= 0:
            raise ValueError(f"joint parameters must be positive: {self}")
        if not 0 <= self.friction_angle_deg < 90:
            raise ValueError(f"friction angle must be in [0, 90), got {self.friction_angle_deg}")

    def softening_length(self, peak: np.ndarray, strength: np.ndarray) -> np.ndarray:
        """``o_t`` (or ``s_t``) for elastic limit ``peak`` and strength ``f_t`` (or ``f_s``)."""
        factor = 3.0 if self.softening == "published" else 1.0 / z_integral()
        return np.maximum(2.0 * peak, factor * self.fracture_energy / strength)


def softening_factor(D: np.ndarray) -> np.ndarray:
    """Munjiza's ``z(D)``: 1 at D = 0, 0 at D = 1."""
    a, b, c = MUNJIZA_ABC
    D = np.clip(D, 0.0, 1.0)
    return (1.0 - (a + b - 1.0) / (a + b) * np.exp(D * (a + c * b) / ((a + b) * (1.0 - a - b)))) * (
        a * (1.0 - D) + b * (1.0 - D) ** c
    )


_Z_INTEGRAL: list[float] = []


def z_integral() -> float:
    """``int_0^1 z(D) dD`` (0.3863), computed once."""
    if not _Z_INTEGRAL:
        _Z_INTEGRAL.append(
            quad(lambda d: float(softening_factor(np.array(d))), 0.0, 1.0, epsabs=1e-13)[0]
        )
    return _Z_INTEGRAL[0]


class JointState(NamedTuple):
    """Joint points after a force evaluation: stresses, damage, stored energy and the
    energy the damage increment dissipated (both per unit joint length)."""

    sigma: np.ndarray
    tau: np.ndarray
    damage: np.ndarray
    energy: np.ndarray
    dissipated: np.ndarray


def _branch_energy(r: np.ndarray) -> np.ndarray:
    """``int_0^r`` of the unit hardening-then-plateau curve ``2r - r^2`` (then 1)."""
    return np.where(r <= 1.0, r * r - r**3 / 3.0, r - 1.0 / 3.0)


def joint_state(
    o: np.ndarray,
    s: np.ndarray,
    h: np.ndarray,
    law: JointLaw,
    damage: np.ndarray,
) -> JointState:
    """Normal and shear stress of joint points with opening ``o`` and sliding ``s``.

    ``damage`` is the damage reached so far (irreversible); the stresses are the
    derivatives ``d phi / d o``, ``d phi / d s`` of the potential at the updated damage
    ``D`` (per unit length): ``f_t o_p r^2`` for ``r = o / o_p < 0`` and
    ``z f_t o_p (r^2 - r^3 / 3)`` (``z f_t o_p (r - 1/3)`` past the peak) in the normal
    direction, ``z f_s s_p (q^2 - q^3 / 3)`` (``q = |s| / s_p``) in shear. The damage
    increment dissipates ``phi(D_old) - phi(D)`` at the current opening (>= 0: ``z``
    decreases), which summed over a joint's failure is the area under its law. Broken
    points (``D >= 1``) carry nothing: the two triangles of a broken edge then meet
    through the fragment contact (:func:`rombench.fom.fdem.body.contact`), whose forces
    are the exact gradient of its potential. (A penalty kept in the broken joint, along
    the mean edge normal, is not: once the sides have turned against each other its
    force does work no potential accounts for, and cutting it off where that happens
    makes or destroys energy at the switch.)
    """
    ft, pen = law.tensile_strength, law.penalty
    op = 2.0 * h * ft / pen
    ot = law.softening_length(op, ft)
    r = o / op

    def normal_stress(z):
        return np.where(
            r < 0.0, 2.0 * r * ft, np.where(r <= 1.0, (2.0 * r - r * r) * z * ft, z * ft)
        )

    # normal stress with the damage so far; its sign decides the shear strength
    sigma = normal_stress(softening_factor(damage))
    tan_phi = np.tan(np.radians(law.friction_angle_deg))
    fs = np.where(sigma < 0.0, law.cohesion - sigma * tan_phi, law.cohesion)
    sp = 2.0 * h * fs / pen
    st = law.softening_length(sp, fs)
    D_now = np.sqrt(
        np.maximum((o - op) / ot, 0.0) ** 2 + np.maximum((np.abs(s) - sp) / st, 0.0) ** 2
    )
    D = np.minimum(np.maximum(damage, D_now), 1.0)
    q = np.abs(s) / sp

    def energy(D_):
        z = softening_factor(D_)
        intact = (
            ft * op * np.minimum(r, 0.0) ** 2
            + z * ft * op * _branch_energy(np.maximum(r, 0.0))
            + z * fs * sp * _branch_energy(q)
        )
        return np.where(D_ >= 1.0, 0.0, intact)

    z = softening_factor(D)
    broken = D >= 1.0
    tau = np.where(broken, 0.0, np.sign(s) * np.where(q <= 1.0, 2.0 * q - q * q, 1.0) * z * fs)
    sigma = np.where(broken, 0.0, normal_stress(z))
    phi = energy(D)
    return JointState(sigma, tau, D, phi, energy(damage) - phi)


def joint_stresses(
    o: np.ndarray,
    s: np.ndarray,
    h: np.ndarray,
    law: JointLaw,
    damage: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(sigma, tau, D)`` of :func:`joint_state`."""
    state = joint_state(o, s, h, law, damage)
    return state.sigma, state.tau, state.damage


#: Damping ratio of the contact dashpot: restitution exp(-pi xi / sqrt(1 - xi^2)) = 0.53
#: for a single contact (Munjiza's Y code damps its contacts as well).
CONTACT_DAMPING = 0.2
