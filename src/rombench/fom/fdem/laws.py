"""The FEMDEM interaction laws: Munjiza's joint (combined single and smeared crack)
model and the contact dashpot constant ([NIROM] sec. 2.4, eq. 12; Munjiza, "The combined
finite-discrete element method", 2004, ch. 7). The numpy reference
(:mod:`rombench.fom.fdem.body`) and the compiled kernels
(:mod:`rombench.fom.fdem.kernels`) both read them from here.
"""

from __future__ import annotations

from dataclasses import dataclass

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


def joint_stresses(
    o: np.ndarray,
    s: np.ndarray,
    h: np.ndarray,
    law: JointLaw,
    damage: np.ndarray,
    length: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normal and shear stress of joint points with opening ``o`` and sliding ``s``.

    ``damage`` is the damage reached so far (irreversible); returns ``(sigma, tau, D)``
    with ``D`` the updated damage. Broken points (``D >= 1``) carry only the contact
    penalty in compression, and only while the two sides still face each other
    (``|s| <= length`` of the edge, penetration ``-o < h``): past that the pair's normal
    is no longer the contact's, and its force would feed energy into the fragments.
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
    z = softening_factor(D)
    q = np.abs(s) / sp
    tau = np.sign(s) * np.where(q <= 1.0, 2.0 * q - q * q, 1.0) * z * fs
    sigma = normal_stress(z)
    broken = D >= 1.0
    facing = (np.abs(s) <= (np.inf if length is None else length)) & (o > -h)
    sigma = np.where(broken, np.where(facing, np.minimum(2.0 * r * ft, 0.0), 0.0), sigma)
    tau = np.where(broken, 0.0, tau)
    return sigma, tau, D


#: Damping ratio of the contact dashpot: restitution exp(-pi xi / sqrt(1 - xi^2)) = 0.53
#: for a single contact (Munjiza's Y code damps its contacts as well).
CONTACT_DAMPING = 0.2
