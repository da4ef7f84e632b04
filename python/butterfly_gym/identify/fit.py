"""The identification's least squares: scaled, bounded, optionally robust, with cluster-robust
standard errors (the windows as clusters)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

__all__ = ["Estimate", "fit"]


@dataclass(frozen=True)
class Estimate:
    """Identified values and their standard errors by name (SI), and the fit's RMS residual
    [rad in the frame stage, m in the others] over its windows."""

    values: dict[str, float]
    standard_errors: dict[str, float]
    rms: float
    windows: int


def fit(residuals: Callable[[np.ndarray], list[np.ndarray]], names: Sequence[str], x0: np.ndarray, scale: np.ndarray,
         lower: np.ndarray, upper: np.ndarray, robust_scale: float | None = None) -> Estimate:
    """Least squares in scaled units, with residuals beyond ``robust_scale`` (None: none) weighed
    down by the soft-L1 loss; the sandwich covariance with the windows as clusters (on the
    loss's reweighted residuals)."""

    def stacked(z: np.ndarray) -> np.ndarray:
        return np.concatenate(residuals(z * scale))

    z0 = np.clip(x0 / scale, lower / scale, upper / scale)
    loss = ("linear", 1.0) if robust_scale is None else ("soft_l1", robust_scale)
    sol = least_squares(stacked, z0, bounds=(lower / scale, upper / scale), x_scale=1.0, diff_step=1e-4,
                        loss=loss[0], f_scale=loss[1])
    blocks = [len(r) for r in residuals(sol.x * scale)]
    res = sol.fun
    # soft L1: rho'(z) = (1 + z)^(-1/2) with z = (r / f)^2; least_squares' jac is already so weighed
    weight = np.ones_like(res) if robust_scale is None else (1.0 + (res / robust_scale) ** 2) ** -0.25
    jac, res = sol.jac, res * weight
    bread = np.linalg.pinv(jac.T @ jac)
    meat = np.zeros_like(bread)
    at = 0
    for n in blocks:
        g = jac[at:at + n].T @ res[at:at + n]
        meat += np.outer(g, g)
        at += n
    w, p = len(blocks), len(names)
    cov = bread @ meat @ bread * (w / max(w - p, 1))
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None)) * scale
    values = sol.x * scale
    return Estimate(dict(zip(names, map(float, values))), dict(zip(names, map(float, se))),
                    float(np.sqrt(np.mean(sol.fun**2))), w)
