"""Matplotlib figures from results (compute elsewhere; each function takes data and optional
axes and returns the figure).  No backend is chosen here: notebooks show the figures inline,
the CLI and scripts choose Agg."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np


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
        label = f"goal {tuple(goal) if not isinstance(goal, str) else goal} m"
        line, = ax_e.plot([r["value"] for r in ok], [r["energy_J"] for r in ok], "o-",
                          label=label)
        ax_t.plot([r["value"] for r in ok], [r["tf_s"] for r in ok], "o-", label=label,
                  color=line.get_color())
        if failed:
            ax_e.plot([r["value"] for r in failed], [ax_e.get_ylim()[0]] * len(failed), "x",
                      color=line.get_color())
    from ..vehicles.params import SWEEP_PARAMETERS
    param = rows[0]["param"] if rows else ""
    for ax, name in ((ax_e, "optimal energy [J]"), (ax_t, "optimal time [s]")):
        ax.set_xlabel(SWEEP_PARAMETERS.get(param, param))
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)
    ax_e.legend()
    fig.tight_layout()
    return fig


def _model(result):
    from .replay import result_model
    return result_model(result)


def _dense(result, samples: int = 600):
    """Times and states/inputs from the result's own interpolants (what the transcription
    means between knots)."""
    t = np.linspace(result.t[0], result.t[-1], samples)
    x, u = result.sample(t)
    return t, x, u


def _objective(result, digits: int = 1) -> str:
    """What the result minimised, for a title: its energy [J], or a benchmark result's
    cost (``cost_N2``, the sum of the squared rotor forces [N^2]: its vehicle has no motor
    model, so no energy; ``apps.rehberg``)."""
    cost = (result.extra or {}).get("cost_N2")
    if cost is not None:
        return f"cost {float(cost):.6g} N^2 (sum of squared rotor forces; no energy model)"
    return f"energy {result.energy_J:.{digits}f} J"


def _title(result) -> str:
    p = result.problem
    what = p.get("name") or (f"{p.get('start')} -> {p.get('goal')} m" if "goal" in p else "")
    return (f"{result.vehicle}: {what}\n{_objective(result)}, end time "
            f"{result.tf_s:.2f} s ({result.method or 'result'})")


def plot_histories(result, axes=None):
    """State and input histories of a result of any model, in its model's panels
    (``Model.histories``), the inputs, the electrical power [W] and the energy [kJ]; drawn
    from the transcription's interpolants; times [s], units on every axis."""
    from ..problems import benchmark
    model = _model(result)
    names = tuple(result.input_names)
    inputs = (model.input_label if names == model.input_names
              else benchmark.INPUT_LABEL if names == benchmark.INPUT_NAMES
              else "inputs [N, N m]" if names[0] == "T" else "inputs")
    panels = list(model.histories) + [(inputs, tuple(result.input_names))]
    t, x, u = _dense(result)
    # a benchmark result (cost_N2) has no motor model: its zero energy column is no power
    power = None if (result.extra or {}).get("cost_N2") is not None else result.power(t)
    extra = [("power [W]", None), ("energy [kJ]", None)] if power is not None else []
    if axes is None:
        n = len(panels) + len(extra)
        cols = 4 if n % 4 == 0 or n > 6 else 3
        rows = (n + cols - 1) // cols
        fig, grid = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.0 * rows + 0.6),
                                 sharex=True, layout="constrained")
        axes = list(np.atleast_1d(grid).flat)
        for ax in axes[n:]:
            ax.axis("off")
        fig.suptitle(_title(result), fontsize=11)
    else:
        axes = list(getattr(axes, "flat", axes))
        fig = axes[0].figure
    hold = result.input_interpolation.drawstyle
    for ax, (label, names) in zip(axes, panels):
        for name in names:
            if name in result.state_names:
                ax.plot(t, x[:, result.state_names.index(name)], label=name)
            elif name in result.input_names:
                ax.plot(result.t, result.input(name), label=name, drawstyle=hold)
        if not ax.lines:  # e.g. the rotor speeds of an OCP-II (thrust/torque) result
            ax.text(0.5, 0.5, "not a state of this formulation", ha="center",
                    transform=ax.transAxes, fontsize=8, color="0.4")
        ax.set_ylabel(label)
        if ax.lines:
            ax.legend(fontsize=7, loc="best")
    if extra:
        ax_p, ax_e = axes[len(panels):len(panels) + 2]
        ax_p.plot(t, power, color="C3")
        ax_p.set_ylabel("power [W]")
        ax_e.plot(t, x[:, result.state_names.index("energy_J")] / 1e3, color="C4")
        ax_e.set_ylabel("energy [kJ]")
    for ax in axes[:len(panels) + len(extra)]:
        ax.set_xlabel("t [s]")
        ax.grid(True, alpha=0.3)
    return fig


def plot_states(result, axes=None):
    """morbidi2016 Fig. 4 (position, velocity, attitude, rates, rotor speeds, inputs), with
    power and energy: :func:`plot_histories`."""
    return plot_histories(result, axes)


def _equal_axes(ax, points: np.ndarray) -> None:
    """The same scale on every axis (a 1 mm wiggle must not look like a hook)."""
    lo, hi = points.min(axis=1), points.max(axis=1)
    half = max(float((hi - lo).max()) / 2, 0.5) * 1.08
    mid = (lo + hi) / 2
    if points.shape[0] == 3:
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
        ax.set_box_aspect((1, 1, 1))
    else:
        ax.set_aspect("equal", adjustable="datalim")


def plot_path(results, ax=None, *, labels=None):
    """The paths of results of one model in its position coordinates (``Model.path``),
    3D axes for three, a plane for two, equal scales, start (o; a ring round the goal when
    the path closes) and goal (*) marked, and the position vias of the first result's
    problem (squares, with their times); legend: vehicle, energy and end time (or
    ``labels``)."""
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    model = _model(results[0])
    names = model.path
    if ax is None:
        fig = plt.figure(figsize=(6.4, 5.6), layout="constrained")
        ax = fig.add_subplot(projection="3d" if len(names) == 3 else None)
    else:
        fig = ax.figure
    points = []
    for i, r in enumerate(results):
        t, x, _ = _dense(r)
        p = np.vstack([x[:, r.state_names.index(n)] for n in names])
        points.append(p)
        cost = (r.extra or {}).get("cost_N2")
        what = f"{r.energy_J:.0f} J" if cost is None else f"cost {float(cost):.4g} N^2"
        lab = labels[i] if labels else f"{r.vehicle}: {what}, {r.tf_s:.2f} s"
        line, = ax.plot(*p, label=lab)
        for w in r.extra.get("waypoints", []):  # the waypoints and their passing times
            ax.scatter(*[[c] for c in w["position"]], marker="D", color=line.get_color())
            ax.text(*w["position"], f"  t = {w['time_s']:.2f} s", fontsize=8)
    first = points[0]
    _mark_vias(ax, results[0], names)
    # a closed loop (start == goal): the start a ring around the goal's star, both seen
    closed = np.linalg.norm(first[:, 0] - first[:, -1]) < 1e-3 * max(np.ptp(first), 1.0)
    ax.scatter(*[[c] for c in first[:, 0]], marker="o", s=260 if closed else 40,
               facecolors="none" if closed else "tab:green", edgecolors="tab:green",
               linewidths=2.0 if closed else 1.0, label="start", zorder=6)
    ax.scatter(*[[c] for c in first[:, -1]], marker="*", s=120, color="tab:red",
               label="goal", zorder=5)
    setters = (ax.set_xlabel, ax.set_ylabel) + ((ax.set_zlabel,) if len(names) == 3 else ())
    for set_label, name in zip(setters, names):
        set_label(f"{name} [m]")
    _equal_axes(ax, np.hstack(points))
    draw_alternatives(ax, results[0], view="3d" if len(names) == 3 else "plane")
    draw_world(ax, results[0], view="3d" if len(names) == 3 else "plane")
    if len(results) == 1 and not labels:
        ax.set_title(_title(results[0]), fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    return fig


def _mark_vias(ax, result, names) -> None:
    """The problem's via states that fix the whole position (``ViaState`` with every one of
    ``names``): a square at the position, labelled with its step's time."""
    marked = False
    for v in (result.problem or {}).get("vias", []):
        fixed = dict(zip(v.get("states", ()), v.get("values", ())))
        if not all(n in fixed for n in names) or not -len(result.t) <= v["knot"] < len(result.t):
            continue
        p = [fixed[n] for n in names]
        ax.scatter(*[[c] for c in p], marker="s", s=50, facecolors="none",
                   edgecolors="k", linewidths=1.5, zorder=6,
                   label=None if marked else "via (position at a step)")
        ax.text(*p, f"  t = {result.t[v['knot']]:.2f} s", fontsize=8)
        marked = True


def plot_top_view(results, ax=None, *, labels=None):
    """3D paths seen from above (x, y) with the obstacles' footprints and the geofence;
    start (o) and goal (*) marked."""
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 5.4), layout="constrained")
    else:
        fig = ax.figure
    for i, r in enumerate(results):
        _, x, _ = _dense(r)
        cost = (r.extra or {}).get("cost_N2")
        what = f"{r.energy_J:.0f} J" if cost is None else f"cost {float(cost):.4g} N^2"
        lab = labels[i] if labels else f"{r.vehicle}: {what}, {r.tf_s:.2f} s"
        ax.plot(x[:, r.state_names.index("x")], x[:, r.state_names.index("y")], label=lab)
    r = results[0]
    ax.plot(r.state("x")[0], r.state("y")[0], "o", color="tab:green", label="start")
    ax.plot(r.state("x")[-1], r.state("y")[-1], "*", ms=12, color="tab:red", label="goal")
    draw_alternatives(ax, r, view="top")
    draw_world(ax, r, view="top")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.set_title("top view", fontsize=10)
    ax.legend(fontsize=8, loc="best")
    return fig


OBSTACLE = dict(color="tab:gray", alpha=0.35)
ALTERNATIVE = dict(color="tab:orange", alpha=0.45, lw=1.0, ls="--")


def draw_alternatives(ax, result, view: str = "3d") -> int:
    """The flights of the candidate routes not chosen (``solve --routes N``), faint and
    dashed, on ``ax`` (``view`` as :func:`draw_world`'s); how many were drawn."""
    n = 0
    for c in result.extra.get("route_candidates") or []:
        if c.get("chosen") or not c.get("path_m"):
            continue
        P = np.asarray(c["path_m"], float)
        cols = P.T if view != "top" else P[:, :2].T
        ax.plot(*cols, **ALTERNATIVE, label=None if n else "other candidate routes")
        n += 1
    return n


def draw_world(ax, result, view: str = "3d") -> None:
    """The result's obstacles (grey), geofence (dashed) and floor (brown) on ``ax``:
    ``view`` "3d" (x, y, z axes), "top" (x, y) or "plane" (the planar model's x, z); each
    obstacle drawn from its shape's surface (:meth:`~drake_energy.problems.shapes.Shape.mesh`)
    or outline."""
    from matplotlib.patches import Polygon
    from ..problems.world import World
    w = (result.problem or {}).get("world") or {}
    obstacles = World.from_dict(w).obstacles if w else ()
    for i, o in enumerate(obstacles):
        kw = dict(OBSTACLE, label="obstacles" if i == 0 else None)
        if view == "3d":
            _surface(ax, o, kw)
        else:
            ax.add_patch(Polygon(o.outline((0, 1)), closed=True, **kw))
    g = w.get("geofence")
    if g is not None and view != "3d":
        i = (0, 1) if view == "top" or len(g) == 4 else (0, 2)
        (x0, x1), (y0, y1) = (g[2 * i[0]], g[2 * i[0] + 1]), (g[2 * i[1]], g[2 * i[1] + 1])
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], "--", color="tab:purple",
                lw=1, label="geofence")
    if w.get("floor") is not None and view == "plane":
        ax.axhline(w["floor"], color="saddlebrown", lw=1.5, label="floor")
    if w.get("floor") is not None and view == "3d":  # the ground under the flight
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        X, Y = np.meshgrid([x0, x1], [y0, y1])
        ax.plot_surface(X, Y, np.full_like(X, w["floor"]), color="saddlebrown", alpha=0.15,
                        linewidth=0)
        lo, hi = ax.get_zlim()  # the same span (equal axes), lifted to the floor
        base = max(lo, w["floor"] - 0.05 * (hi - lo))
        ax.set_zlim(base, base + (hi - lo))
    if obstacles and view != "3d":
        ax.autoscale_view()


def _surface(ax, o, kw) -> None:
    """An obstacle as a translucent surface on 3D axes: its shape's triangles."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    V, F = o.mesh()
    ax.add_collection3d(Poly3DCollection(V[F], facecolor=kw["color"], alpha=kw["alpha"],
                                         edgecolor="none"))


def plot_path_3d(results, ax=None, *, labels=None):
    """3D paths of one or more results (morbidi2016 Fig. 3, ganchaudhuri Fig. 2):
    :func:`plot_path`."""
    return plot_path(results, ax, labels=labels)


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
        drawstyle = r.input_interpolation.drawstyle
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


def plot_monte_carlo(rows: list[dict], axes=None):
    """Histograms of realized energy [J] (the planned energy marked) and terminal error
    [cm] over Monte Carlo draws of the closed-loop tracking."""
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    else:
        fig = axes[0].figure
    ok = [r for r in rows if r.get("realized_energy_J") is not None
          and np.isfinite(r["realized_energy_J"])]
    ax_e, ax_t = axes
    ax_e.hist([r["realized_energy_J"] for r in ok], bins=max(5, len(ok) // 3), color="C0")
    if ok:
        ax_e.axvline(ok[0]["planned_energy_J"], color="k", ls="--", label="planned")
        ax_e.legend(fontsize=8)
    ax_e.set_xlabel("realized energy [J]")
    ax_t.hist([100 * r["terminal_error_m"] for r in ok], bins=max(5, len(ok) // 3),
              color="C1")
    ax_t.set_xlabel("terminal error [cm]")
    from matplotlib.ticker import MaxNLocator
    for ax in axes:
        ax.set_ylabel("draws [-]")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"closed-loop tracking, {len(ok)} of {len(rows)} draws flown", fontsize=10)
    return fig


def plot_tracking(flown, axes=None):
    """Planned (dashed) against flown (solid) position [m] and rotor speeds [rad/s], the
    tracking error [cm] and the energy [kJ] of a ``drake-energy track`` result."""
    from .results import Result
    planned = Result.from_dict(flown.extra["planned"])
    model = _model(flown)
    if axes is None:
        fig, grid = plt.subplots(2, 2, figsize=(11, 7), sharex=True, layout="constrained")
        axes = list(grid.flat)
        fig.suptitle(f"{flown.vehicle}: planned (dashed) and flown (solid)", fontsize=11)
    else:
        axes = list(getattr(axes, "flat", axes))
        fig = axes[0].figure
    t, xp, _ = _dense(planned)
    for name in model.position_names:
        line, = axes[0].plot(flown.t, flown.state(name), label=name)
        axes[0].plot(t, xp[:, planned.state_names.index(name)], "--", color=line.get_color())
    axes[0].set_ylabel("position [m]")
    for name in model.state_names[model.rotors]:
        line, = axes[1].plot(flown.t, flown.state(name), label=name)
        axes[1].plot(t, xp[:, planned.state_names.index(name)], "--", color=line.get_color())
    axes[1].set_ylabel("rotor speed [rad/s]")
    e = flown.extra
    if "distance_from_original_plan_m" in e:  # re-planned: the plan in force moves
        axes[2].plot(flown.t, 100 * np.asarray(e["tracking_error_m"]),
                     label="to the plan in force")
        axes[2].plot(flown.t, 100 * np.asarray(e["distance_from_original_plan_m"]), ":",
                     label="to the original plan")
        for k, t0 in enumerate(e.get("replan_adopted_at_s", [])):
            axes[2].axvline(t0, color="0.8", lw=0.6, zorder=0,
                            label="re-plan adopted" if k == 0 else None)
    else:
        axes[2].plot(flown.t, 100 * np.asarray(e["tracking_error_m"]))
    axes[2].set_ylabel("tracking error [cm]")
    axes[3].plot(flown.t, flown.state("energy_J") / 1e3, label="flown")
    axes[3].plot(t, xp[:, planned.state_names.index("energy_J")] / 1e3, "--", label="planned")
    axes[3].set_ylabel("energy [kJ]")
    for ax in axes:
        ax.set_xlabel("t [s]")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    return fig


def identification_figure(ident, axes=None):
    """An identification (``identify.Identification``) against its data: thrust against
    rotor speed, the supply's power against thrust, and the relative residuals.

    ``axes``: three matplotlib axes or None for a new figure."""
    if axes is None:
        fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    else:
        fig = axes[0].figure
    ax_t, ax_p, ax_r = axes
    rpm = 30.0 / np.pi
    gf = 1.0 / 9.80665e-3
    w, T, P = ident.speed, ident.thrust, ident.supply_power
    grid = np.linspace(0.0, float(np.max(w)), 200)
    ax_t.plot(w * rpm, T * gf, ".", ms=3, alpha=0.4, label=f"measured ({len(w)} rows)")
    ax_t.plot(grid * rpm, ident.thrust_model(grid) * gf, "-", color="k",
              label=f"kappa_b w^2, kappa_b = {ident.kappa_b:.4g}")
    ax_t.set_xlabel("rotor speed [rpm]")
    ax_t.set_ylabel("thrust per rotor [gf]")
    ax_p.plot(T * gf, P, ".", ms=3, alpha=0.4, label="measured")
    ax_p.plot(ident.thrust_model(grid) * gf, ident.power_model(grid), "-", color="k",
              label=f"{ident.rotors} P(w) + avionics {ident.avionics_power:.3g} W")
    ax_p.set_xlabel("thrust per rotor [gf]")
    ax_p.set_ylabel("supply power [W]")
    big = T >= 0.1 * np.max(T)
    ax_r.plot(w[big] * rpm, 100 * (ident.thrust_model(w[big]) - T[big]) / T[big], ".", ms=3,
              alpha=0.4, label=f"thrust (RMS {100 * ident.fit.thrust_rms:.1f} %)")
    ax_r.plot(w * rpm, 100 * (ident.power_model(w) - P) / P, ".", ms=3, alpha=0.4,
              label=f"power (RMS {100 * ident.fit.power_rms:.1f} %)")
    ax_r.axhline(0.0, color="k", lw=0.8)
    ax_r.set_xlabel("rotor speed [rpm]")
    ax_r.set_ylabel("model - measured [%]")
    cv = ident.cross_validated
    ax_r.set_title(f"{ident.folds}-fold CV: thrust {100 * cv.thrust_rms:.1f} %, power "
                   f"{100 * cv.power_rms:.1f} % RMS", fontsize=9)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    from pathlib import Path
    fig.suptitle("identified from " + ", ".join(Path(f).name for f in ident.files), fontsize=10)
    fig.tight_layout()
    return fig


def flight_log_figure(ident, axes=None, flight: int = 0):
    """A flight-log identification (``flightlogs.Identification``) against its data: the
    measured and the modelled battery power over time for one flight (``flight``: its
    index), and the power against the airspeed for all (the samples in level cruise, and
    the fitted model's level-flight curve at the mean mass).

    ``axes``: two matplotlib axes or None for a new figure."""
    from ..performance.flightlogs import model_power
    from ..models import aero
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    else:
        fig = axes[0].figure
    ax_t, ax_v = axes
    frame = ident.fit.frame
    log, pay = ident.logs[flight], ident.payloads[flight]
    s = log.airborne
    t = log.t[s] - log.t[s][0]
    ax_t.plot(t, log.power[s], "-", lw=0.8, label="measured (V I)")
    ax_t.plot(t, np.asarray(model_power(log, frame, pay), float), "-", lw=1.0, color="k",
              label="model, from the motion")
    ax_t.set_xlabel("time [s]")
    ax_t.set_ylabel("battery power [W]")
    ax_t.set_title(f"flight {log.name} ({pay:g} kg)")
    ax_t.legend(loc="best", fontsize=8)
    for g in ident.logs:
        s = g.airborne
        level = (np.abs(g.v[s, 2]) < 0.3) & (g.phase[s] == "cruise")
        ax_v.plot(np.hypot(g.v[s, 0], g.v[s, 1])[level], g.power[s][level], ".", ms=1.5,
                  alpha=0.3, color="C0")
    V = np.linspace(0.0, 15.0, 151)
    for p in sorted(set(ident.payloads)):
        z = np.zeros_like(V)
        P = aero.motion_power((V, z, z), (z, z, z), (0.0, 0.0, 0.0), frame.mass + p, frame.ff,
                              frame.n_rotors, frame.g, frame.avionics_power)
        ax_v.plot(V, P, "-", label=f"model, level, {p:g} kg")
    ax_v.set_xlabel("airspeed (ground speed, no wind) [m/s]")
    ax_v.set_ylabel("battery power [W]")
    ax_v.set_title("level cruise samples, all flights")
    ax_v.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig
