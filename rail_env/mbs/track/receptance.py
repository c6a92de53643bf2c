"""Frequency response of the elastic track: point receptance at the rail crown (modal over the
complex modes of each block, or direct), static compliance, and the resonances of a receptance.

The methods live in :class:`ReceptanceMixin`, a base of
:class:`~rail_env.mbs.track.model.ElasticTrack`, so they stay ``track.receptance(…)`` while the
model module keeps to the coordinates and the multibody interface.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from rail_env import _validation as val


class ReceptanceMixin:
    """Frequency-domain methods of :class:`~rail_env.mbs.track.model.ElasticTrack`; they use its
    ``blocks()``, ``mass``, ``load_vector`` and ``static_state``."""

    @cached_property
    def _state_modes(self):
        """Per block the complex modes of the damped block in state space, (λ, V, V⁻¹):
        d/dt [q; v] = S [q; v] + [0; M⁻¹Q], S = [[0, I], [−M⁻¹K, −M⁻¹C]] = V diag(λ) V⁻¹."""
        out = []
        for dofs, K, C in self.blocks():
            n = len(dofs)
            mi = 1.0 / self.mass[dofs]
            S = np.zeros((2 * n, 2 * n))
            S[:n, n:] = np.eye(n)
            S[n:, :n] = -mi[:, None] * K
            S[n:, n:] = -mi[:, None] * C
            lam, V = np.linalg.eig(S)
            out.append((lam, V, np.linalg.inv(V)))
        return out

    def receptance(self, frequencies, x: float = 0.0, *, direction: str = "vertical",
                   rail: int = 0, method: str = "modal") -> np.ndarray:
        """Point receptance (n_f,) complex [m/N] at the rail crown, position x [m] on ``rail``,
        for a harmonic force at the same point in ``direction`` ("vertical" z or "lateral" y,
        track frame). x = 0 is above a sleeper, x = Δx_S/2 between sleepers.

        ``method`` "modal": H(ω) = Σ_k u_k w_k / (iω − λ_k) over the complex (non-proportionally
        damped) modes of each block, computed once per track; "direct": solve
        (K − ω²M + iωC) per frequency and block (the reference, slower)."""
        f = val.finite_array("frequencies", frequencies, ndim=1)
        comp = {"vertical": 2, "lateral": 1}
        val.choice("direction", direction, comp)
        val.choice("method", method, ("modal", "direct"))
        unit = np.zeros(4)
        unit[comp[direction]] = 1.0
        g = self.load_vector(x, rail, unit)
        w = 2 * np.pi * f
        out = np.zeros(len(f), dtype=complex)
        for b, (dofs, K, C) in enumerate(self.blocks()):
            gb = g[dofs]
            if not np.any(gb):
                continue
            if method == "direct":
                A = K[None] - (w**2)[:, None, None] * np.diag(self.mass[dofs])[None] + 1j * w[:, None, None] * C[None]
                out += np.linalg.solve(A, np.broadcast_to(gb, (len(w), len(gb)))[..., None])[..., 0] @ gb
            else:
                lam, V, Vi = self._state_modes[b]
                n = len(dofs)
                u = gb @ V[:n]  # output: displacement gᵀq
                r = Vi[:, n:] @ (gb / self.mass[dofs])  # input: force into the velocity equations
                out += (1.0 / (1j * w[:, None] - lam[None, :])) @ (u * r)
        return out

    def static_deflection(self, x: float = 0.0, *, direction: str = "vertical", rail: int = 0) -> float:
        """Static point compliance [m/N] at x: gᵀ K⁻¹ g for a unit force in ``direction``."""
        comp = {"vertical": 2, "lateral": 1}
        val.choice("direction", direction, comp)
        unit = np.zeros(4)
        unit[comp[direction]] = 1.0
        return float(self.static_state([x], [rail], [unit]) @ self.load_vector(x, rail, unit))


def resonances(frequencies, receptance, *, prominence: float = 0.05) -> np.ndarray:
    """Frequencies [Hz] of the peaks of |receptance| whose prominence in log10|H| is at least
    ``prominence`` (0.05 ≈ 12 %), ascending; the grid's small ripples are not peaks."""
    from scipy.signal import find_peaks

    f = np.asarray(frequencies, dtype=float)
    idx, _ = find_peaks(np.log10(np.abs(receptance)), prominence=prominence)
    return f[idx]
