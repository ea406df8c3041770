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


def plot_states(result, axes=None, *, label: str | None = None, style: str = "-"):
    """State and input histories of a 3D result, as morbidi2016 Fig. 4 (2x3 panels).

    Panels: position [m], velocity [m/s], attitude [rad], attitude rates [rad/s], rotor
    speeds [rad/s], rotor accelerations [rad/s^2] (or thrust/torques for OCP-II results).
    """
    if axes is None:
        fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    else:
        fig = axes.flat[0].figure
    axes = list(getattr(axes, "flat", axes))
    t = result.t
    groups = [("position [m]", ["x", "y", "z"]), ("velocity [m/s]", ["vx", "vy", "vz"]),
              ("attitude [rad]", ["phi", "theta", "psi"]),
              ("attitude rate [rad/s]", ["phi_dot", "theta_dot", "psi_dot"]),
              ("rotor speed [rad/s]", ["w1", "w2", "w3", "w4"])]
    for ax, (title, names) in zip(axes, groups):
        for name in names:
            if name in result.state_names:
                ax.plot(t, result.state(name), style, label=f"{name}" + (f" {label}" if label
                                                                           else ""))
        ax.set_title(title, fontsize=10)
    ax = axes[5]
    for name in result.input_names:
        ax.plot(t, result.input(name), style, label=name)
    ax.set_title("inputs " + ("[rad/s^2]" if result.input_names[0] == "a1" else "[N, N m]"),
                 fontsize=10)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes[3:]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def plot_path_3d(results, ax=None, *, labels=None):
    """3D paths of one or more results (morbidi2016 Fig. 3, ganchaudhuri Fig. 2)."""
    if ax is None:
        fig = plt.figure(figsize=(6, 5))
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    for i, r in enumerate(results):
        lab = labels[i] if labels else f"{r.problem.get('goal')}"
        ax.plot(r.state("x"), r.state("y"), r.state("z"), label=lab)
        ax.scatter([r.state("x")[-1]], [r.state("y")[-1]], [r.state("z")[-1]], marker="o")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=7)
    return fig
