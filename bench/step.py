"""Physics per 10 ms control step in the three regimes of ``butterfly_core::workload``, timed in
Rust (no Python per step), as criterion's ``cargo bench --bench step`` times them: the ball
rolling in the waist, a trained policy's recorded torques replayed from their start states (the
runs of ``crates/butterfly-core/tests/data`` in a source checkout), and uniform random torques
within 0.1 N m with a rolling restart after a drop.
"""

from __future__ import annotations

import statistics
from pathlib import Path

from butterfly_gym._native import control_step_seconds

#: The recorded policy runs of a source checkout: a start state row, then one torque per row.
POLICY_RUNS = [Path(__file__).resolve().parents[1] / "crates" / "butterfly-core" / "tests" / "data" / f"policy_seed{s}.csv"
               for s in (9, 3, 17)]


def recorded_runs(paths: list[Path] = POLICY_RUNS) -> list[tuple[list[float], list[float], list[float]]]:
    """``(q, qd, torques)`` of each recorded run at ``paths``."""
    runs = []
    for path in paths:
        if not path.exists():
            raise FileNotFoundError(f"the step benchmark replays the recorded runs {path}: run it from a source checkout")
        rows = [line for line in path.read_text().splitlines() if line and not line.startswith("#")]
        start = [float(x) for x in rows[0].split(",")]
        runs.append((start[:4], start[4:], [float(x) for x in rows[1:]]))
    return runs


def table(steps: int = 20_000, repeats: int = 7) -> dict[str, float]:
    """Microseconds per control step of each regime: the median of ``repeats`` timings of
    ``steps`` steps, the regimes taken in turn (single timings on a shared machine vary)."""
    runs = recorded_runs()
    cases = {"rolling in the waist": ("rolling", None), "replay of recorded policy torques": ("replay", runs),
             "uniform random torques with restarts": ("random", None)}
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(repeats):
        for name, (regime, data) in cases.items():
            times[name].append(1e6 * control_step_seconds(regime, steps, data))
    return {name: statistics.median(t) for name, t in times.items()}
