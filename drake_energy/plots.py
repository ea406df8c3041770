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


def _model(result):
    from .replay import result_model
    return result_model(result)


def plot_histories(result, axes=None):
    """State and input histories of a result of any model, in its model's panels
    (``Model.histories``) plus one for the inputs; times [s], units on every axis."""
    model = _model(result)
    inputs = (model.input_label if tuple(result.input_names) == model.input_names
              else "inputs [N, N m]" if result.input_names[0] == "T" else "inputs")
    panels = list(model.histories) + [(inputs, tuple(result.input_names))]
    if axes is None:
        cols = 3
        rows = (len(panels) + cols - 1) // cols
        fig, grid = plt.subplots(rows, cols, figsize=(4.3 * cols, 3.2 * rows), sharex=True)
        axes = list(grid.flat)
        for ax in axes[len(panels):]:
            ax.axis("off")
    else:
        axes = list(getattr(axes, "flat", axes))
        fig = axes[0].figure
    for ax, (title, names) in zip(axes, panels):
        for name in names:
            values = (result.state(name) if name in result.state_names
                      else result.input(name))
            ax.plot(result.t, values, label=name)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("t [s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_path(results, ax=None, *, labels=None):
    """The paths of results of one model in its position coordinates (``Model.path``):
    3D axes for three, a plane for two."""
    model = _model(results[0])
    names = model.path
    if ax is None:
        fig = plt.figure(figsize=(6, 5))
        ax = fig.add_subplot(projection="3d" if len(names) == 3 else None)
    else:
        fig = ax.figure
    for i, r in enumerate(results):
        lab = labels[i] if labels else f"{r.problem.get('goal')}"
        line, = ax.plot(*[r.state(n) for n in names], label=lab)
        for w in r.extra.get("waypoints", []):  # the waypoints and their passing times
            ax.scatter(*[[c] for c in w["position"]], marker="D", color=line.get_color())
            ax.text(*w["position"], f"  t = {w['time_s']:.2f} s", fontsize=8)
    setters = (ax.set_xlabel, ax.set_ylabel) + ((ax.set_zlabel,) if len(names) == 3 else ())
    for set_label, name in zip(setters, names):
        set_label(f"{name} [m]")
    ax.legend(fontsize=7)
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


def plot_planar(results, axes=None, *, labels=None, styles=None):
    """Planar results as morbidi2021 Fig. 3: x(t), z(t), u1(t), u2(t) and the xz path.

    ``axes``: five axes or None for a new figure; one line per result (e.g. solid free T,
    dashed T_min, dotted comparison T as in the paper).
    """
    if axes is None:
        fig, grid = plt.subplots(2, 3, figsize=(13, 6.5))
        axes = list(grid.flat)[:5]
        grid.flat[5].axis("off")
    else:
        axes = list(getattr(axes, "flat", axes))
        fig = axes[0].figure
    styles = styles or ["-", "--", ":", "-."]
    for i, r in enumerate(results):
        lab = labels[i] if labels else f"T = {r.tf_s:.3f} s"
        st = styles[i % len(styles)]
        drawstyle = "steps-post" if r.input_interpolation == "zero_order_hold" else "default"
        axes[0].plot(r.t, r.state("x"), st, label=lab)
        axes[1].plot(r.t, r.state("z"), st, label=lab)
        axes[2].plot(r.t, r.input("a_r"), st, label=lab, drawstyle=drawstyle)
        axes[3].plot(r.t, r.input("a_l"), st, label=lab, drawstyle=drawstyle)
        axes[4].plot(r.state("x"), r.state("z"), st, label=lab)
    for ax, (xl, yl) in zip(axes, (("t [s]", "x [m]"), ("t [s]", "z [m]"),
                                   ("t [s]", "u1 = dw_r/dt [rad/s^2]"),
                                   ("t [s]", "u2 = dw_l/dt [rad/s^2]"), ("x [m]", "z [m]"))):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, alpha=0.3)
    axes[4].set_aspect("equal", adjustable="datalim")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_convergence(result, ax=None):
    """J(u^l, T^l) over the iterations of the indirect method (morbidi2021 Fig. 4a)."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 4))
    else:
        fig = ax.figure
    history = result.extra.get("history_J")
    if not history:
        raise ValueError("this result has no iteration history (not an indirect solve)")
    ax.semilogy(range(len(history)), history)
    ax.set_xlabel("iteration l")
    ax.set_ylabel("J(u^l, T^l) [J]")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"indirect method: {result.solver_status}", fontsize=9)
    fig.tight_layout()
    return fig


def plot_xz(results, ax=None, *, labels=None, styles=None):
    """3D results projected onto the xz plane (morbidi2016 Fig. 5a: 1.3 kg solid, 1.0 kg
    dashed)."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(5, 4.5))
    else:
        fig = ax.figure
    styles = styles or ["-", "--", ":", "-."]
    for i, r in enumerate(results):
        lab = labels[i] if labels else f"{r.vehicle} {r.problem.get('mass_kg', '')} kg"
        ax.plot(r.state("x"), r.state("z"), styles[i % len(styles)], label=lab)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
