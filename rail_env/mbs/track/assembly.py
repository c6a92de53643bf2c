"""Assembly of the elastic ring track: rail section → ring modes (paper eq. 28) → pad and ballast
coupling blocks in the Bloch-block layout of :class:`~rail_env.mbs.track.model.ElasticTrack`.

Pads and ballast are Winkler layers: the pad over the rail seat (length ``pad_length`` × the
rail-foot width) integrated with Gauss points on the foot underside, acting in the inclined rail
frame (normal to the 1:40 seat and in shear); the ballast under each sleeper end over a footprint.
"""

from __future__ import annotations

import functools

import math
from dataclasses import replace

import numpy as np

from rail_env.mbs.track.model import ElasticTrack, _bloch_of_column, sleeper_basis
from rail_env.mbs.track.parameters import ElasticTrackParameters


def _gauss(n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    return x, w


def _rot(theta: float) -> np.ndarray:
    """3×3 rotation about x by θ (y → z): section frame → track frame."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rigid_map(d: np.ndarray) -> np.ndarray:
    """(…, 3, 6): displacement at offset d (…, 3) of a rigid body with (t, r): t + r × d."""
    out = np.zeros(d.shape[:-1] + (3, 6))
    out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = 1.0
    dx, dy, dz = d[..., 0], d[..., 1], d[..., 2]
    out[..., 0, 4], out[..., 0, 5] = dz, -dy
    out[..., 1, 3], out[..., 1, 5] = -dz, dx
    out[..., 2, 3], out[..., 2, 4] = dy, -dx
    return out


def elastic_track(parameters: ElasticTrackParameters | None = None, *, section=None,
                  modes=None, cache: bool = True) -> ElasticTrack:
    """Build the elastic ring track: rail section → ring modes → pad/ballast coupling blocks.

    ``section`` (a RailSection, default the UIC60 section meshed at ``element_size``) and
    ``modes`` (RailModes for this ring) may be passed in to reuse them. ``cache``: keep the ring
    modes in the rail_env cache directory (the assembly itself takes well under a second)."""
    import time

    from rail_env.fem.rail_modes import rail_modes
    from rail_env.fem.waveguide import rail_section

    p = ElasticTrackParameters() if parameters is None else parameters
    t0 = time.perf_counter()
    if modes is None:
        if section is None:
            section = rail_section(E=p.E, nu=p.nu, rho=p.rho, element_size=p.element_size)
        modes = rail_modes(section, ring_length=p.ring_length, max_frequency=p.max_frequency, cache=cache)
    if abs(modes.ring_length - p.ring_length) > 1e-9:
        raise ValueError(f"modes: built for a ring of {modes.ring_length} m, the track has {p.ring_length} m")
    track = _assemble(p, modes)
    return replace(track, build_time=time.perf_counter() - t0)


@functools.lru_cache(maxsize=1)
def default_track() -> ElasticTrack:
    """`elastic_track()` with the default parameters, built once per process (an ElasticTrack is
    immutable; the default of `modal_track` and so of ``build_model(track_model="elastic")``)."""
    return elastic_track()


def _assemble(p: ElasticTrackParameters, modes) -> ElasticTrack:
    n_s, dx = p.n_sleepers, p.sleeper_spacing
    nodes = modes.section.mesh.nodes
    crown_z = nodes[:, 1].max()
    z_b = nodes[:, 1].min()
    foot = nodes[np.abs(nodes[:, 1] - z_b) < 1e-9]
    y0, y1 = foot[:, 0].min(), foot[:, 0].max()
    angles = np.array([math.atan(p.inclination), -math.atan(p.inclination)])
    rail_y = np.array([p.rail_axis_y, -p.rail_axis_y])

    # --- rail modes -----------------------------------------------------------------------
    c = modes.c
    n_r = modes.n_modes
    kappa = modes.wavenumbers
    beta = modes.beta
    a = modes.scale
    head = modes.head_motion()[modes.wave] * a[:, None]

    # --- pad quadrature: (x offsets ξ_g, foot points y_p) and weights [m²] ---------------
    gx, wx = _gauss(p.pad_points[0])
    gy, wy = _gauss(p.pad_points[1])
    xi = 0.5 * p.pad_length * gx
    yp = 0.5 * (y0 + y1) + 0.5 * (y1 - y0) * gy
    area_w = np.outer(0.5 * p.pad_length * wx, 0.5 * (y1 - y0) * wy)  # (g, p) sums to the pad area
    k_pad = p.pad_stiffness / (p.pad_length * (y1 - y0)) * np.array([p.pad_shear_ratio, p.pad_shear_ratio, 1.0])
    c_pad = p.pad_damping / (p.pad_length * (y1 - y0)) * np.array([p.pad_shear_ratio, p.pad_shear_ratio, 1.0])
    foot_vals = modes.values_at(np.column_stack([yp, np.full_like(yp, z_b + 1e-9)]))[modes.wave]  # (n_r, p, 3)
    foot_vals *= a[:, None, None]

    # sleeper geometry: CoG below the seat by half the sleeper height
    w_s, l_s, h_s = p.sleeper_size
    cog_z = (z_b - crown_z) - 0.5 * h_s
    # rigid maps (rail r, g, p): section-frame pad displacement of sleeper motion (3, 6)
    sl_map = np.zeros((2, len(xi), len(yp), 3, 6))
    for r in range(2):
        R = _rot(angles[r])
        for g in range(len(xi)):
            for ip in range(len(yp)):
                P = np.array([xi[g], *(np.array([rail_y[r], 0.0]) + R[1:, 1:] @ [yp[ip], z_b - crown_z])])
                sl_map[r, g, ip] = R.T @ _rigid_map(P - np.array([0.0, 0.0, cog_z]))
    # ballast: per end a 2×2 Gauss footprint at the sleeper bottom
    fx, fy = p.ballast_footprint
    bx, bw = _gauss(2)
    kb_area = p.ballast_stiffness / (fx * fy) * np.array([p.ballast_shear_ratio, p.ballast_shear_ratio, 1.0])
    cb_area = p.ballast_damping / (fx * fy) * np.array([p.ballast_shear_ratio, p.ballast_shear_ratio, 1.0])
    Kb = np.zeros((6, 6))
    Cb = np.zeros((6, 6))
    for y_end in rail_y:
        for i in range(2):
            for j in range(2):
                d = np.array([0.5 * fx * bx[i], y_end + 0.5 * fy * bx[j], -0.5 * h_s])
                S = _rigid_map(d)
                wgt = 0.25 * fx * fy * bw[i] * bw[j]
                Kb += wgt * S.T @ (kb_area[:, None] * S)
                Cb += wgt * S.T @ (cb_area[:, None] * S)
    Ixx, Iyy, Izz = p.sleeper_inertia
    mass = np.concatenate([np.ones(2 * n_r), np.tile([p.sleeper_mass] * 3 + [Ixx, Iyy, Izz], n_s)])

    # --- blocks -----------------------------------------------------------------------------
    E = sleeper_basis(n_s)
    m_of_col = _bloch_of_column(n_s)
    m_of_mode = np.minimum(c % n_s, n_s - c % n_s)
    xj = np.arange(n_s) * dx
    ptr, dofs_all, mptr, Kf, Cf = [0], [], [0], [], []
    damping_rail = 2 * p.rail_damping * 2 * np.pi * modes.frequencies
    for m in range(n_s // 2 + 1):
        rm = np.flatnonzero(m_of_mode == m)
        cols = np.flatnonzero(m_of_col == m)
        sdofs = (2 * n_r + 6 * cols[:, None] + np.arange(6)).ravel()
        dofs = np.concatenate([rm, n_r + rm, sdofs])
        nb, ni = len(dofs), len(rm)
        K = np.zeros((nb, nb))
        C = np.zeros((nb, nb))
        # Pad energy ½ Σ_(j,r,g,p,d) w_gp k_d (u_rail − u_sleeper)_d², evaluated by sums that
        # factor over the sleepers j (rail part: trig(κ_i(x_j + ξ_g) + β_i) × foot value).
        ph = kappa[rm][None, None, :] * (xj[:, None, None] + xi[None, :, None]) + beta[rm]
        trig = (np.sin(ph), np.cos(ph), np.cos(ph))  # per direction d: (j, g, i)
        fv = foot_vals[rm]  # (i, p, 3)
        Ecol = E[:, cols]  # (j, k)
        for Mat, kd in ((K, k_pad), (C, c_pad)):
            rr = np.zeros((ni, ni))
            rs = np.zeros((2, ni, len(cols), 6))
            for d in range(3):
                wf = fv[:, :, d][None] * (area_w * kd[d])[:, None, :]  # (g, i, p)
                for g in range(len(xi)):
                    tg = trig[d][:, g, :]  # (j, i)
                    rr += (tg.T @ tg) * (wf[g] @ fv[:, :, d].T)
                    Z = tg.T @ Ecol  # (i, k)
                    for r in range(2):
                        Y = wf[g] @ sl_map[r, g, :, d, :]  # (i, 6)
                        rs[r] -= Z[:, :, None] * Y[:, None, :]
            seat = np.einsum("rgp,rgpde,d,rgpdf->ef", np.broadcast_to(area_w, (2,) + area_w.shape),
                             sl_map, kd, sl_map)
            for r in range(2):
                Mat[r * ni:(r + 1) * ni, r * ni:(r + 1) * ni] = rr
                Mat[r * ni:(r + 1) * ni, 2 * ni:] = rs[r].reshape(ni, -1)
                Mat[2 * ni:, r * ni:(r + 1) * ni] = rs[r].reshape(ni, -1).T
            Mat[2 * ni:, 2 * ni:] = np.kron(np.eye(len(cols)), seat)
        nr2 = 2 * len(rm)
        w2 = (2 * np.pi * modes.frequencies[rm]) ** 2
        K[np.arange(nr2), np.arange(nr2)] += np.tile(w2, 2)
        C[np.arange(nr2), np.arange(nr2)] += np.tile(damping_rail[rm], 2)
        for ic in range(len(cols)):
            s = slice(nr2 + 6 * ic, nr2 + 6 * ic + 6)
            K[s, s] += Kb
            C[s, s] += Cb
        ptr.append(ptr[-1] + nb)
        dofs_all.append(dofs)
        mptr.append(mptr[-1] + nb * nb)
        Kf.append(0.5 * (K + K.T).ravel())
        Cf.append(0.5 * (C + C.T).ravel())
    return ElasticTrack(
        parameters=p, modes=modes, mass=mass,
        block_ptr=np.array(ptr, dtype=np.int64), block_dofs=np.concatenate(dofs_all).astype(np.int64),
        matrix_ptr=np.array(mptr, dtype=np.int64), K_blocks=np.concatenate(Kf), C_blocks=np.concatenate(Cf),
        head=np.ascontiguousarray(head), mode_c=c.astype(np.int64),
        mode_sin=(beta > 0.25 * np.pi).astype(np.int64), rail_angle=angles,
    )
