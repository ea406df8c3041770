"""Matplotlib figures from results (compute elsewhere; each function takes data and optional
axes and returns the figure)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402


def plot_sweep(rows: list[dict], axes=None):
    """Optimal energy and time against the swept value, one line per mission (Figs. 6, 7).

    ``axes``: two matplotlib axes (energy, time) or None for a new figure.  Failed solves
    are left out of the lines and marked with an x at the bottom of the energy axes.
    """
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    else:
        fig = axes[0].figure
    ax_e, ax_t = axes
    for goal in dict.fromkeys(r["goal"] for r in rows):
        ok = sorted((r for r in rows if r["goal"] == goal and r["success"]),
                    key=lambda r: r["value"])
        failed = [r for r in rows if r["goal"] == goal and not r["success"]]
        label = f"M({goal})"
        line, = ax_e.plot([r["value"] for r in ok], [r["energy_J"] for r in ok], "o-",
                          label=label)
        ax_t.plot([r["value"] for r in ok], [r["tf_s"] for r in ok], "o-", label=label,
                  color=line.get_color())
        if failed:
            ax_e.plot([r["value"] for r in failed], [ax_e.get_ylim()[0]] * len(failed), "x",
                      color=line.get_color())
    param = rows[0]["param"] if rows else ""
    for ax, name in ((ax_e, "optimal energy [J]"), (ax_t, "optimal time [s]")):
        ax.set_xlabel(param)
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)
    ax_e.legend()
    fig.tight_layout()
    return fig
