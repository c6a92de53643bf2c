"""The 2.5-D rail-section waveguide (paper eq. 28): section properties and free-wave dispersion.

References: closed-form rectangle properties; Saint-Venant torsion series of the rectangle
(Timoshenko & Goodier, Theory of Elasticity, §109); thin-walled shear centre of a mono-symmetric
I-section (e = h·I₂/(I₁ + I₂), e.g. Young & Budynas, Roark's Formulas, Table 9.3); Timoshenko
beam, rod and torsion dispersion; EN 13674-1 (60E1: 76.70 cm², 3038 cm⁴, 512.3 cm⁴).
"""

import numpy as np
import pytest

from rail_env.fem.waveguide import rail_section
from rail_env.units import from_si

B, H = 0.04, 0.08


def rectangle(b=B, h=H):
    return np.array([[-b / 2, -h / 2], [b / 2, -h / 2], [b / 2, h / 2], [-b / 2, h / 2]])


def i_section(tf_top=0.004, tf_bot=0.004, b_top=0.06, b_bot=0.10, h=0.10, tw=0.004):
    """Mono-symmetric I (clear web height h), z = 0 at the top."""
    zt, zb = -tf_top, -h - tf_top  # underside of the top flange, top of the bottom flange
    return np.array([
        [-b_bot / 2, zb - tf_bot], [b_bot / 2, zb - tf_bot], [b_bot / 2, zb], [tw / 2, zb],
        [tw / 2, zt], [b_top / 2, zt], [b_top / 2, 0.0], [-b_top / 2, 0.0], [-b_top / 2, zt],
        [-tw / 2, zt], [-tw / 2, zb], [-b_bot / 2, zb],
    ])


@pytest.fixture(scope="module")
def bar():
    return rail_section(rectangle(), element_size=0.008)


def test_rectangle_section_properties(bar):
    # closed form: A = bh, I = bh³/12, centroid and shear centre at the centre (double symmetry)
    assert bar.area == pytest.approx(B * H, rel=1e-12)
    assert bar.second_moment_vertical == pytest.approx(B * H**3 / 12, rel=1e-10)
    assert bar.second_moment_lateral == pytest.approx(H * B**3 / 12, rel=1e-10)
    assert np.allclose(bar.centroid, 0.0, atol=1e-12)
    assert np.allclose(bar.shear_centre, 0.0, atol=1e-5)
    # Saint-Venant torsion of a rectangle a ≥ b (Timoshenko & Goodier §109), series to convergence
    n = np.arange(1, 400, 2)
    J = H * B**3 / 3 * (1 - 192 / np.pi**5 * B / H * np.sum(np.tanh(n * np.pi * H / (2 * B)) / n**5))
    assert bar.torsion_constant == pytest.approx(J, rel=5e-3)
    # energy shear coefficient (ν → 0) of the rectangle: 5/6 in both directions
    assert bar.shear_coefficient("vertical") == pytest.approx(5 / 6, rel=5e-3)
    assert bar.shear_coefficient("lateral") == pytest.approx(5 / 6, rel=5e-3)


def test_rectangle_dispersion_against_beam_rod_and_torsion(bar):
    E, rho, G = bar.E, bar.rho, bar.G
    Ip = bar.second_moment_vertical + bar.second_moment_lateral
    f0 = bar.frequencies(0.0, 6)
    # κ = 0: four rigid waves (y, z, roll in-plane; x axial), then nothing below 10 kHz
    assert np.all(f0[:4] < 1.0) and f0[4] > 10e3
    for kappa in (0.5, 1.0, 2.0):
        f = bar.frequencies(kappa, 4)
        lat = bar.timoshenko_frequency(kappa, "lateral")
        ver = bar.timoshenko_frequency(kappa, "vertical")
        tors = kappa * np.sqrt(G * bar.torsion_constant / (rho * Ip)) / (2 * np.pi)
        rod = kappa * np.sqrt(E / rho) / (2 * np.pi)
        ref = np.sort([lat, ver, tors, rod])
        assert f == pytest.approx(ref, rel=5e-3), (kappa, f, ref)


def test_i_section_shear_centre_thin_walled():
    # Roark: shear centre from the top flange centre line e = h I_bot/(I_top + I_bot) with the
    # flange second moments about the web (thin walls: t/h = 0.04, so ~1 % of h)
    sec = rail_section(i_section(), element_size=0.004)
    i_top, i_bot = 0.004 * 0.06**3 / 12, 0.004 * 0.10**3 / 12
    h_c = 0.10 + 0.004  # between the flange centre lines
    e = h_c * i_bot / (i_top + i_bot)
    z_top = -0.002  # top flange centre line
    assert sec.shear_centre[0] == pytest.approx(0.0, abs=1e-5)
    assert sec.shear_centre[1] == pytest.approx(z_top - e, abs=0.01 * h_c)


@pytest.fixture(scope="module")
def uic60():
    return rail_section(element_size=0.008)  # default outline: rail_env.profiles.uic60_section()


def test_uic60_section_properties(uic60):
    # EN 13674-1 60E1: 76.70 cm², I_v 3038 cm⁴, I_l 512.3 cm⁴ (tolerances of issue #7)
    assert from_si(uic60.area, "cm2") == pytest.approx(76.70, rel=0.01)
    assert from_si(uic60.second_moment_vertical, "cm4") == pytest.approx(3038.0, rel=0.02)
    assert from_si(uic60.second_moment_lateral, "cm4") == pytest.approx(512.3, rel=0.02)
    # symmetric about its vertical axis: centroid and shear centre on it; shear centre in the
    # lower web, between the centroid and the foot (the foot is the stiffer flange laterally)
    yc, zc = uic60.centroid
    ys, zs = uic60.shear_centre
    assert abs(yc) < 1e-4 and abs(ys) < 1e-4
    assert -0.172 < zs < zc


def test_uic60_low_wavenumber_bending_against_timoshenko(uic60):
    # Timoshenko beam with the section's own A, I and shear coefficient: within 2 % (issue #7)
    for kappa in (0.25, 0.5, 1.0):
        f = uic60.frequencies(kappa, 3)
        assert f[0] == pytest.approx(uic60.timoshenko_frequency(kappa, "lateral"), rel=0.02)
        assert f[1] == pytest.approx(uic60.timoshenko_frequency(kappa, "vertical"), rel=0.02)


def test_uic60_first_cross_section_waves(uic60):
    """At κ = 0 the first deformable in-plane waves are web bending (head swaying on the web,
    antisymmetric) and foot flapping (symmetric), expected at a few kHz (issue #7; Thompson,
    Railway Noise and Vibration, 2009, §3.4 for UIC60: ~1–6 kHz)."""
    f, shapes = uic60.modes(0.0, 10)
    nodes = uic60.mesh.nodes
    assert np.sum(f < 10.0) == 4  # rigid: y, z, roll (in-plane) and x (axial)
    head = nodes[:, 1] > -0.03
    tip_l = (nodes[:, 1] < -0.16) & (nodes[:, 0] < -0.06)
    tip_r = (nodes[:, 1] < -0.16) & (nodes[:, 0] > 0.06)
    web, foot = [], []
    for fk, s in zip(f, shapes):
        if fk < 10.0 or np.abs(s[:, 0]).max() > 0.5 * np.abs(s).max():
            continue  # rigid or axial (warping) wave
        wl, wr = s[tip_l, 2].mean(), s[tip_r, 2].mean()
        sym, anti = 0.5 * (wl + wr), 0.5 * (wl - wr)
        if abs(anti) > abs(sym) and abs(s[head, 1].mean()) > 0.1 * abs(anti):
            web.append(fk)  # antisymmetric: head sways on the bending web, the foot rocks
        elif abs(sym) > 5 * abs(anti) and abs(sym) > 3 * abs(s[head, 2].mean()):
            foot.append(fk)  # symmetric: both foot tips move vertically in phase
    assert web and 0.8e3 < web[0] < 3e3, web
    assert foot and 2e3 < foot[0] < 8e3, foot


def test_torsion_constant_converges_with_the_mesh():
    # docs/architecture.md §5.2: error against the Saint-Venant series on a log–log fit; quadratic elements
    # give the energy-like J with an error close to O(h³–h⁴) on these graded Triangle meshes
    n = np.arange(1, 400, 2)
    J = H * B**3 / 3 * (1 - 192 / np.pi**5 * B / H * np.sum(np.tanh(n * np.pi * H / (2 * B)) / n**5))
    hs = np.array([0.01, 0.005, 0.0025])
    err = [abs(rail_section(rectangle(), element_size=h).torsion_constant / J - 1) for h in hs]
    slope = np.polyfit(np.log(hs), np.log(err), 1)[0]
    assert slope > 2.5 and err[-1] < 1e-4, (slope, err)
