"""The rolling reference trajectories of the Rust tests (``crates/butterfly-core/tests/data/
waist_*.csv``) come from their generator in the repository: run again, it writes the committed
files (headers exactly, values to the integrator's accuracy at rtol 1e-12)."""

import runpy
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parents[1] / "crates" / "butterfly-core" / "tests" / "data"


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    out = tmp_path_factory.mktemp("reference")
    generator = runpy.run_path(str(DATA / "generate_waist.py"))
    generator["write"](out)
    return out, generator["CASES"]


def test_the_generator_writes_the_committed_reference_trajectories(generated):
    out, cases = generated
    assert sorted(cases) == sorted(p.name for p in DATA.glob("waist_*.csv"))
    for name in cases:
        ours, committed = (out / name).read_text().splitlines(), (DATA / name).read_text().splitlines()
        assert ours[:4] == committed[:4], name
        a, b = (np.loadtxt(lines[4:], delimiter=",") for lines in (ours, committed))
        assert a.shape == b.shape
        # coordinates [rad, m] to 1e-10 and rates to 1e-9: a tenth of what the Rust tests
        # allow the simulator at tolerance 1e-11 (crates/butterfly-core/tests/reference.rs)
        np.testing.assert_allclose(a[:, :5], b[:, :5], rtol=0, atol=1e-10, err_msg=name)
        np.testing.assert_allclose(a[:, 5:], b[:, 5:], rtol=0, atol=1e-9, err_msg=name)
