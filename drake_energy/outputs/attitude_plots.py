"""Figures of a flight's attitude in 3D (any attitude: a quaternion state): the path with
the body's thrust axis drawn at intervals, red where the body is upside down (its thrust
axis below the horizon).  Takes plain arrays (compute elsewhere) and returns the figure."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..models.quaternion import thrust_axes


def plot_attitude_path(p, q, *, every: int = 3, length: float = 0.12, title: str = "",
                       axes=None):
    """The positions ``p`` (M, 3) [m] and, every ``every`` samples (and at every upside-down
    one), the thrust axis of the attitudes ``q`` (M, 4) as an arrow of ``length`` [m]:
    blue upright, red upside down; in 3D and seen from the side (the y-z plane).
    ``axes``: a 3D axes and a 2D one, or None for a new figure."""
    if axes is None:
        fig = plt.figure(figsize=(11.5, 4.8))
        axes = (fig.add_subplot(1, 2, 1, projection="3d"), fig.add_subplot(1, 2, 2))
        fig.subplots_adjust(wspace=0.3)  # the 3D axes' z label clear of the side view's
    ax3, ax2 = axes
    fig = ax3.figure
    p = np.asarray(p, float)
    up = thrust_axes(q)
    down = up[:, 2] < 0
    show = [k for k in range(len(p)) if k % every == 0 or down[k]]
    ax3.plot(p[:, 0], p[:, 1], p[:, 2], color="0.3", lw=1.2)
    ax2.plot(p[:, 1], p[:, 2], color="0.3", lw=1.2)
    for k in show:
        color = "tab:red" if down[k] else "tab:blue"
        ax3.quiver(p[k, 0], p[k, 1], p[k, 2], *(length * up[k]), color=color, lw=1.0)
        ax2.annotate("", xy=(p[k, 1] + length * up[k, 1], p[k, 2] + length * up[k, 2]),
                     xytext=(p[k, 1], p[k, 2]),
                     arrowprops=dict(arrowstyle="->", color=color, lw=1.0))
    for ax, pts in ((ax3, (p[0], p[-1])), (ax2, (p[0, 1:], p[-1, 1:]))):
        ax.scatter(*pts[0], color="tab:green", s=30, label="start", zorder=3)
        ax.scatter(*pts[1], color="k", s=30, label="goal", zorder=3)
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    lo, hi = p.min(axis=0) - length, p.max(axis=0) + length
    half = 0.5 * float((hi - lo).max())
    mid = 0.5 * (lo + hi)
    for set_lim, c in ((ax3.set_xlim, 0), (ax3.set_ylim, 1), (ax3.set_zlim, 2)):
        set_lim(mid[c] - half, mid[c] + half)
    ax2.set_xlabel("y [m]")
    ax2.set_ylabel("z [m]")
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.grid(True, alpha=0.3)
    ax2.set_title("seen from the side (thrust axis: blue upright, red upside down)")
    ax3.set_title(title)
    ax2.legend(loc="best")
    return fig
