"""Static flexibility with inertia relief and the residual flexibility of a truncated basis.

References: the spectral theorem — the static flexibility of a free body with inertia relief at
a set of points is the sum over all its elastic modes of φφᵀ/ω² (Craig & Bampton 1968; MacNeal,
"A hybrid method of component mode synthesis", Comput. Struct. 1, 1971), checked against a dense
eigen-decomposition of every mode of a small mesh; the residual flexibility R = G − Σ_kept φφᵀ/ω²
is then positive semidefinite and makes the quasi-static response exact for any cut-off (the
static correction of #16).
"""

import numpy as np
import pytest
import scipy.linalg as sl

from rail_env.fem.axisymmetric import _reduction, axisymmetric_modes, harmonic_matrices, lumped_axis_mass
from rail_env.fem.mesh import Mesh
from rail_env.fem.static_flexibility import _loads, static_flexibility
from rail_env.fem.wheelset_geometry import default_wheelset_axis_masses, default_wheelset_outline
from rail_env.mbs.elastic_wheelset import ElasticWheelset


@pytest.fixture(scope="module")
def small():
    """A coarse wheelset (≈ 1 200 nodes), harmonics 0…3: small enough for every mode densely."""
    basis = axisymmetric_modes(default_wheelset_outline(), E=210e9, nu=0.3, rho=7850.0, max_frequency=1000.0,
                               element_size=0.08, axis_masses=default_wheelset_axis_masses(), harmonics=3,
                               cache=False)
    return ElasticWheelset(basis=basis)


@pytest.fixture(scope="module")
def wheelset():
    basis = axisymmetric_modes(default_wheelset_outline(), E=210e9, nu=0.3, rho=7850.0, max_frequency=1500.0,
                               element_size=0.035, axis_masses=default_wheelset_axis_masses(), cache=False)
    return ElasticWheelset(basis=basis)


def _spectral_sum(ws):
    """Σ φφᵀ/ω² over EVERY elastic mode of harmonics 0…3, from dense generalised eigenproblems."""
    b = ws.basis
    mesh = Mesh(b.nodes, b.elements)
    K00, K01, K11, M = harmonic_matrices(mesh, b.E, b.nu, b.rho)
    lumped = list(zip(b.axis_mass_nodes, b.axis_masses[:, 1]))
    fun = ws.coupling_functionals
    G = np.zeros((len(fun), len(fun)))
    n_rigid = 0
    for k in range(4):
        ck = 2 * np.pi if k == 0 else np.pi
        for part, families in ((("rv", (1,)), ("t", (2,))) if k == 0 else (("all", (1, 2)),)):
            P = _reduction(mesh, k, part)
            Kk = (P.T @ (ck * (K00 + k * K01 + k * k * K11)) @ P).toarray()
            Mk = (P.T @ (ck * M + lumped_axis_mass(mesh.n_nodes, k, lumped)) @ P).toarray()
            lam, vec = sl.eigh(Kk, Mk)
            elastic = lam > 1.0  # rigid-body modes sit at |λ| < 1e-2 rad²/s², the first elastic at > 1e5
            n_rigid += int((~elastic).sum()) * len(families)
            for fam in families:
                phi = (P.T @ _loads(fun, mesh.n_nodes, k, fam)).T @ vec[:, elastic]
                G += (phi / lam[elastic]) @ phi.T
    return G, n_rigid


def test_static_flexibility_is_the_sum_over_every_elastic_mode(small):
    G_modes, n_rigid = _spectral_sum(small)
    assert n_rigid == 6  # a free body: axial shift, spin (k = 0); two shifts, two tilts (k = 1, both families)
    G = small.static_flexibility
    assert np.abs(G - G_modes).max() <= 1e-7 * np.abs(G).max()
    assert np.all(np.linalg.eigvalsh(G) > 0)  # every coupling coordinate is flexible


def test_residual_flexibility_makes_the_quasi_static_response_exact_for_any_cut_off(wheelset):
    rng = np.random.default_rng(0)
    loads = rng.normal(size=(3, len(wheelset.coupling_coordinates))) * 1e4
    exact = loads @ wheelset.static_flexibility
    i_z = wheelset.coupling_coordinates.index("wheel_rail_left.z")
    for f in (200.0, 500.0, 1000.0):
        cut = wheelset.cut_off(f)
        assert cut.n_modes < wheelset.n_modes
        R = cut.residual_flexibility
        assert np.linalg.eigvalsh(R).min() >= -1e-9 * np.abs(R).max()  # the missing modes' share ≥ 0
        np.testing.assert_allclose(cut.static_response(loads), exact, rtol=0, atol=1e-9 * np.abs(exact).max())
        # without the correction the vertical contact compliance misses most of its value
        modal = cut.static_flexibility[i_z, i_z] - R[i_z, i_z]
        assert modal < 0.7 * cut.static_flexibility[i_z, i_z]
    # the full basis is corrected too: its modes above 1.5 kHz still matter for the vertical wheel
    assert wheelset.residual_flexibility[i_z, i_z] > 0.2 * wheelset.static_flexibility[i_z, i_z]


def test_coupling_matrix_carries_the_shapes_and_the_rim_roll(wheelset):
    n3 = 3 * wheelset.n_coupling
    np.testing.assert_array_equal(wheelset.coupling_matrix[:n3].reshape(wheelset.coupling_shapes.shape),
                                  wheelset.coupling_shapes)
    # vertical wheel loads with the axle boxes pushing down: right-handed roll of the left rim < 0
    # and of the right rim > 0 (both incline outwards, paper Fig. 11)
    names = wheelset.coupling_coordinates
    F = np.zeros((1, len(names)))
    for side in ("left", "right"):
        F[0, names.index(f"wheel_rail_{side}.z")] = 56e3
        F[0, names.index(f"bearing_{side}.z")] = -56e3
    w = wheelset.static_response(F)[0]
    assert w[names.index("wheel_rail_left.roll")] < 0 < w[names.index("wheel_rail_right.roll")]
    assert w[names.index("wheel_rail_left.roll")] == pytest.approx(-w[names.index("wheel_rail_right.roll")], rel=1e-2)


def test_cut_off_rejects_a_limit_beyond_the_basis(wheelset):
    with pytest.raises(ValueError, match="max_frequency"):
        wheelset.cut_off(2 * wheelset.basis.max_frequency)
    with pytest.raises(ValueError, match="loads"):
        wheelset.static_response(np.zeros((1, 3)))
    cut = wheelset.cut_off(300.0)
    assert np.all(cut.basis.frequencies <= 300.0)
    assert np.array_equal(cut.basis.harmonics[cut.partner], cut.basis.harmonics)  # double modes kept in pairs


def test_default_wheelset_builds_through_the_cache(tmp_path, monkeypatch):
    # ElasticWheelset.default() passes harmonics=None to the cached basis builder
    monkeypatch.setenv("RAIL_ENV_CACHE", str(tmp_path))
    ws = ElasticWheelset.default(max_frequency=400.0, element_size=0.06)
    again = ElasticWheelset.default(max_frequency=400.0, element_size=0.06)
    assert ws.n_modes > 0
    np.testing.assert_array_equal(ws.basis.frequencies, again.basis.frequencies)
    assert list(tmp_path.glob("axisymmetric-*.npz"))


def test_coupling_follows_the_contact_along_the_running_surface(wheelset):
    """Issue #16: the mode shapes at the actual contact position on the tread, not at a fixed
    tape-circle node."""
    C = wheelset.coupling_matrix
    n3 = 3 * wheelset.n_coupling
    for w in range(2):
        nodes, dist, rad = wheelset.running_surfaces[w]
        assert np.all(np.diff(dist) > 0) and dist[0] < 0.70 < 0.80 < dist[-1]  # flange tip … field side
        T = wheelset.tread_coupling(w, 0.75)  # the tape circle is a node: the coupling point itself
        np.testing.assert_array_equal(T[:3], C[3 * w:3 * w + 3])
        np.testing.assert_array_equal(T[4:], C[n3 + 3 * w + 1:n3 + 3 * w + 3])
        np.testing.assert_allclose(T[3], C[n3 + 3 * w], atol=0.01 * np.abs(C[n3 + 3 * w]).max())  # roll stencil
        # continuous along the surface, and different on the flange root
        a, b = wheelset.tread_coupling(w, 0.73), wheelset.tread_coupling(w, 0.73 + 1e-7)
        assert np.abs(a - b).max() < 1e-4 * np.abs(a).max()
        assert np.abs(wheelset.tread_coupling(w, 0.70)[2] - T[2]).max() > 0.05 * np.abs(T[2]).max()
    with pytest.raises(ValueError, match="distance"):
        wheelset.tread_functionals(0, 0.5)
    # the static vertical compliance grows from the tread towards the flange root
    G = static_flexibility(wheelset.basis, wheelset.tread_functionals(0, 0.75) + wheelset.tread_functionals(0, 0.70))
    assert G[8, 8] > 1.5 * G[2, 2]
