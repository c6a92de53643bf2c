"""FASTSIM (Kalker 1982): linear limit = Kalker's coefficients, saturation at μF, signs,
symmetry, frictional power. Comparison with the exact solver: test_tangential.py."""

import numpy as np
import pytest

from rail_env.contact import Material, fastsim, kalker_coefficients
from rail_env.contact.fastsim import fastsim_kernel

M = Material(nu=0.28)
A, B, F, MU, V = 5e-3, 4e-3, 50e3, 0.3, 50.0


def _lin(cr):
    C11, C22, C23, _ = kalker_coefficients(A / B, M.nu)
    G, c = M.G, np.sqrt(A * B)
    return np.array([-G * c * c * C11 * cr[0], -G * c * c * C22 * cr[1] - G * c**3 * C23 * cr[2]])


@pytest.mark.parametrize("cr", [(1e-5, 0, 0), (0, 1e-5, 0), (0, 0, 1e-3), (2e-6, -3e-6, 4e-4)])
def test_linear_limit_equals_kalker(cr):
    # the flexibilities L1, L2, L3 are chosen so that FASTSIM reproduces Kalker's linear theory
    s = fastsim(A, B, creepage=cr, force=F, mu=MU, velocity=V, material=M, nx=40, ny=40)
    np.testing.assert_allclose(s.force, _lin(cr), rtol=2e-3, atol=1e-3 * np.abs(_lin(cr)).max())
    assert not s.slip.any()


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
def test_saturation_and_power_at_full_sliding(bound):
    # full sliding: |F| = μF_n exactly (bound normalised) and P → μ F_n V |ξ| (rigid sliding)
    xi = 0.2
    s = fastsim(A, B, creepage=(xi, 0, 0), force=F, mu=MU, velocity=V, material=M, bound=bound)
    assert s.force[0] == pytest.approx(-MU * F, rel=1e-9)
    assert s.power == pytest.approx(MU * F * V * xi, rel=0.01)
    assert s.slip.mean() > 0.95
    assert s.power_density.min() >= 0
    assert s.power == pytest.approx(np.sum(s.power_density * (2 * A / 40) * np.sqrt(1 - (s.y / B) ** 2) * (2 * B / 40)), rel=1e-9)


def test_signs_and_mirror_symmetry():
    s = fastsim(A, B, creepage=(1e-3, 2e-3, 0.0), force=F, mu=MU, velocity=V, material=M)
    assert s.force[0] < 0 and s.force[1] < 0  # forces oppose creepage
    m = fastsim(A, B, creepage=(1e-3, -2e-3, 0.0), force=F, mu=MU, velocity=V, material=M)
    assert m.force[1] == pytest.approx(-s.force[1], rel=1e-12)
    assert m.force[0] == pytest.approx(s.force[0], rel=1e-12)
    # spin mirrors too: (η, φ) → (−η, −φ) reverses Fy and Mz
    p = fastsim(A, B, creepage=(0, 1e-3, 2.0), force=F, mu=MU, velocity=V, material=M)
    q = fastsim(A, B, creepage=(0, -1e-3, -2.0), force=F, mu=MU, velocity=V, material=M)
    assert q.force[1] == pytest.approx(-p.force[1], rel=1e-12)
    assert q.moment == pytest.approx(-p.moment, rel=1e-12)


def test_kernel_matches_wrapper_and_slip_opposes_traction():
    C11, C22, C23, _ = kalker_coefficients(A / B, M.nu)
    cr = (1e-3, 1e-3, 0.5)
    k = fastsim_kernel(A, B, *cr, F, MU, M.G, C11, C22, C23, 30, 25, V)
    s = fastsim(A, B, creepage=cr, force=F, mu=MU, velocity=V, material=M, nx=30, ny=25)
    assert k == pytest.approx((s.force[0], s.force[1], s.moment, s.power), rel=1e-12)
    dot = (s.traction * s.slip_velocity).sum(axis=0)
    assert np.all(dot[s.slip] < 0)


def test_bad_input():
    with pytest.raises(ValueError, match="mu"):
        fastsim(A, B, creepage=(0, 0, 0), force=F, mu=0.0, velocity=V)
    with pytest.raises(ValueError, match="force"):
        fastsim(A, B, creepage=(0, 0, 0), force=-1.0, mu=MU, velocity=V)
    with pytest.raises(ValueError, match="bound"):
        fastsim(A, B, creepage=(0, 0, 0), force=F, mu=MU, velocity=V, bound="square")
    with pytest.raises(ValueError, match="xi"):
        fastsim(A, B, creepage=(np.nan, 0, 0), force=F, mu=MU, velocity=V)
    z = fastsim(A, B, creepage=(1e-3, 0, 0), force=0.0, mu=MU, velocity=V)
    assert z.force.tolist() == [0.0, 0.0] and not z.contact.any()


_REPEAT = """
import hashlib, numpy as np
from rail_env.contact.fastsim import fastsim_kernel
rng = np.random.default_rng(0)
h = hashlib.sha256()
for x in rng.uniform((2e-3, 1e-3, -4e-3, -6e-3, -2.0, 1e4), (8e-3, 4e-3, 4e-3, 6e-3, 2.0, 8e4), (300, 6)):
    h.update(np.array(fastsim_kernel(*x, 0.3, 8e10, 4.0, 3.7, 1.5, 4, 4, 100.0)).tobytes())
print(h.hexdigest())
"""


def test_compiled_and_cached_kernels_agree_bitwise(tmp_path):
    # the first run after installation compiles, later runs load numba's cache: both must give
    # the same bits, or a chaotic simulation (hunting) does not repeat from one run to the next
    # (it did not with the "reassoc" fast-math flag; see FASTMATH)
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    runs = [subprocess.run([sys.executable, "-c", _REPEAT], env=env, capture_output=True, text=True,
                           check=True).stdout.strip() for _ in range(2)]
    assert any(tmp_path.rglob("*.nbi")), "the first run should have written numba's cache"
    assert runs[0] == runs[1]
