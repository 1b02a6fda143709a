"""The standard pick-and-place path: up 25 mm, 305 mm along x, down 25 mm, its two corners blended by arcs.

The path of the platform's centre P (the tool tip is ``tool_length`` below it, the same motion) as a function
of its arc length s [mm], with its first and second derivatives in s: a gate of five pieces (a line up, a
quarter circle of radius ``blend`` into the horizontal, the horizontal, a quarter circle down, a line down).
The rotation alpha runs linearly in s from its start to its end (docs/model.md, section 19).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

#: The standard cycle [mm]: the lift, the way along x, and its default corner blend (half the lift: the tool leaves
#: the belt and meets it vertically for 12.5 mm).
LIFT_MM = 25.0
WAY_MM = 305.0
DEFAULT_BLEND_MM = 12.5
#: The least blend [mm]: a sharper corner is one the drives must all but stop at, a path of another kind.
MIN_BLEND_MM = 1.0


@dataclass(frozen=True)
class GatePath:
    """One way of the cycle: from ``start`` (x, y, z [mm]) up ``lift``, along x by ``way``, down ``lift``.

    Attributes
    ----------
    start : tuple (x, y, z) [mm], the pick point of P (z down)
    lift, way, blend : float [mm]; MIN_BLEND_MM <= blend <= lift and 2 blend <= way
    alpha : tuple (alpha at the start, alpha at the end) [rad] (both 0 for a platform that does not turn)
    backwards : bool: the same path run from its end to its start (the way back)
    """

    start: tuple
    lift: float = LIFT_MM
    way: float = WAY_MM
    blend: float = DEFAULT_BLEND_MM
    alpha: tuple = (0.0, 0.0)
    backwards: bool = False

    def __post_init__(self):
        for name in ("lift", "way", "blend"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v <= 0:
                raise ParameterError(name, f"expected a positive number of mm, got {v!r}")
        if not MIN_BLEND_MM <= self.blend <= min(self.lift, self.way / 2):
            raise ParameterError(
                "blend", f"expected at least {MIN_BLEND_MM:g} mm and at most the lift ({self.lift:g} mm) and half the "
                f"way, got {self.blend:g} mm",
            )  # fmt: skip

    @property
    def pieces(self) -> np.ndarray:
        """The arc lengths where the five pieces end [mm], shape (5,)."""
        h, L, r = self.lift, self.way, self.blend
        lengths = [h - r, np.pi * r / 2, L - 2 * r, np.pi * r / 2, h - r]
        return np.cumsum(lengths)

    @property
    def length(self) -> float:
        """The path's length [mm] (of P's position; the rotation is carried along)."""
        return float(self.pieces[-1])

    def corners(self) -> np.ndarray:
        """The arc lengths where one piece meets the next (the curvature jumps there), shape (k,)."""
        p = self.pieces[:-1]
        # a piece of zero length (blend = lift, or 2 blend = way) makes two joints one
        return np.unique(p[(p > 0) & (p < self.length)])

    def at(self, s, side: str = "right"):
        """Poses and their first and second derivatives in s at arc lengths ``s`` [mm].

        Parameters
        ----------
        s : ndarray (N,) in [0, length]
        side : "right" or "left": at a corner, the piece after it or before it (the curvature jumps there)

        Returns
        -------
        X, X_s, X_ss : ndarray (N, 4): x, y, z [mm], alpha [rad]; per mm and per mm^2
        """
        s = np.asarray(s, dtype=float)
        S = self.length
        u = S - s if self.backwards else s
        # the piece each point lies on; run backwards, "right" of s is "left" of u
        flip = {"right": "left", "left": "right"}[side] if self.backwards else side
        k = np.clip(np.searchsorted(self.pieces, u, side="right" if flip == "right" else "left"), 0, 4)
        start = np.concatenate([[0.0], self.pieces[:-1]])[k]
        v = u - start  # the arc length along the piece
        h, L, r = self.lift, self.way, self.blend
        x0, y0, z0 = self.start
        ex, ez = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
        P0 = np.array([x0, y0, z0], dtype=float)
        K1, K2 = P0 - h * ez, P0 + L * ex - h * ez  # the gate's two corners before blending
        pos, d1, d2 = (np.zeros((len(u), 3)) for _ in range(3))
        phi = v / r
        c, sn = np.cos(phi)[:, None], np.sin(phi)[:, None]
        pieces = (
            (P0 - v[:, None] * ez, -ez + 0 * c, 0 * c * ez),
            (K1 + r * (ex + ez) + r * (-c * ex - sn * ez), sn * ex - c * ez, (c * ex + sn * ez) / r),
            (K1 + r * ex + v[:, None] * ex, ex + 0 * c, 0 * c * ex),
            (K2 + r * (ez - ex) + r * (sn * ex - c * ez), c * ex + sn * ez, (-sn * ex + c * ez) / r),
            (K2 + r * ez + v[:, None] * ez, ez + 0 * c, 0 * c * ez),
        )
        for i, (p, t, n) in enumerate(pieces):
            on = k == i
            pos[on], d1[on], d2[on] = p[on], t[on], n[on]
        a0, a1 = self.alpha
        alpha = a0 + (a1 - a0) * u / S
        sign = -1.0 if self.backwards else 1.0
        X = np.concatenate([pos, alpha[:, None]], axis=1)
        X_s = sign * np.concatenate([d1, np.full((len(u), 1), (a1 - a0) / S)], axis=1)
        X_ss = np.concatenate([d2, np.zeros((len(u), 1))], axis=1)
        return X, X_s, X_ss
