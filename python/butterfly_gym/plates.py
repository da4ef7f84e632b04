"""Plate outlines ``delta(phi_p)`` [m] in the plate frame, ``phi_p`` from the plate's y axis towards x.

Each function returns a validated :class:`butterfly_gym.Plate`; an outline that reaches the axis
(``delta <= 0``) is refused with ``ValueError``, and a ball too large for its concave parts is
refused when a :class:`butterfly_gym.Simulator` is built with it.
"""

from collections.abc import Sequence

from butterfly_gym import _native, checks
from butterfly_gym._native import BUTTERFLY_A, BUTTERFLY_B, Plate

__all__ = ["Butterfly", "Circle", "Ellipse", "Fourier", "Measured", "MEASURED_COS"]

#: Cosine coefficients [m] of the outline measured on a real robot (the core's ``MEASURED_COS``).
MEASURED_COS = tuple(_native.MEASURED_COS)


def Butterfly(a: float = BUTTERFLY_A, b: float = BUTTERFLY_B) -> Plate:  # noqa: N802 (reads as a shape)
    """The outline ``delta = a - b cos(2 phi_p)`` [m]; the defaults (0.1095 m, 0.0405 m, from the
    core) are the robot's plate (docs/physics.md section 1)."""
    return Plate.butterfly(a, b)


def Circle(radius: float) -> Plate:  # noqa: N802
    """A circle of radius ``radius`` [m] about the axis."""
    return Plate.circle(radius)


def Ellipse(a: float, b: float) -> Plate:  # noqa: N802
    """A centred ellipse with semi-axes ``a`` along the plate x axis and ``b`` along y [m]."""
    return Plate.ellipse(a, b)


def Fourier(cos: Sequence[float], sin: Sequence[float] = ()) -> Plate:  # noqa: N802
    """``delta = sum_k cos[k] cos(k phi_p) + sin[k] sin(k phi_p)`` [m]; ``sin[0]`` is ignored."""
    return Plate.fourier(checks.reals("cos", cos), checks.reals("sin", sin))


def Measured() -> Plate:  # noqa: N802
    """The outline measured on a real robot (:data:`MEASURED_COS`)."""
    return Plate.fourier(list(MEASURED_COS), [])
