"""The text a command prints about a result: the solve summary, the mesh study table, the
thrust/torque (OCP-II) and sliding-mode baseline summaries."""

from __future__ import annotations


def _defects(mesh) -> str:
    """The worst interval defect [m] of each mesh of a refinement, "-" where none was
    measured (a solve that did not converge is not verified: its row has None)."""
    return " -> ".join("-" if r.get("worst_defect_m") is None else f"{r['worst_defect_m']:.1e}"
                       for r in mesh)


def summary(result) -> str:
    """Human-readable lines for a result."""
    v = result.verification
    free = _free_goal_states(result)
    goal = f"{_goal(result.problem.get('goal'))} m"
    lines = [
        f"vehicle        {result.vehicle}   problem {result.problem.get('kind')}   "
        + (f"model {result.problem['model']}   "  # a model other than the vehicle's own
           if result.problem.get("model") == "quaternion" else "")
        + (f"guess's end {goal} ({', '.join(free)} free)" if free else f"goal {goal}"),
        f"energy         {result.energy_J:.2f} J  ({result.energy_J / 1e3:.4f} kJ)"
        + _avionics_note(result),
        f"end time       {result.tf_s:.4f} s",
        f"solver         {result.solver_name or result.solver}: "
        f"{result.solver_status}, {_iterations(result)}{_passes_note(result)}, "
        f"{result.solve_time_s:.2f} s ({result.knots} knots, {result.method})",
    ]
    stopped = result.stopped_by_time or result.extra.get("budget_reached")
    if result.stopped_by_time or result.extra.get("budget_reached") == "time":
        lines.append("stopped by time the time limit you set (--time-limit) ran out before the "
                     "solve converged: your limit stopped it, not the problem"
                     + after_the_limit(result))
    if result.extra.get("budget_reached") == "iterations":
        n, k = result.extra["iterations_total"], result.extra.get("solves", 1)
        lines.append(f"limit reached  the iteration cap (--max-iter) is spent: {n} iterations "
                     f"over {k} solve{'s' if k != 1 else ''}, before a verified result")
    mesh = result.extra.get("mesh_history")
    if mesh:
        lines.append(
            "mesh           " + " -> ".join(str(r["knots"]) for r in mesh) + " knots, worst "
            "interval defect " + _defects(mesh)
            + " m" + (f" ({result.extra['refinement_stopped']})"
                      if result.extra.get("refinement_stopped") else ""))
    if v:
        from ..verification.verify import Report
        rep = Report.from_dict(v)
        # a budget stopped the solve: what was checked is its last iterate, not a result
        verdict = (f"of the last iterate only (stopped before it converged, not a result), "
                   f"its checks {'pass' if rep.passed else 'fail'}" if stopped else
                   'PASSED' if rep.passed else 'FAILED')
        lines.append(
            f"verification   {verdict}: re-simulated energy "
            f"{rep.energy_resimulated_J:.2f} J (rel. error {rep.energy_rel_error:.1e}), end "
            f"{rep.knot_terminal_position_error_m:.1e} m "
            + (f"from the imposed end ({', '.join(free)} free)" if free else "from the goal")
            + ", open loop "
            f"{rep.terminal_position_error_m:.2e} m "
            f"({'checked' if rep.open_loop_check == 'applied' else 'reported'}), rotor "
            f"speed {round(rep.min_rotor_speed_rad_s, 1) + 0.0:.1f}.."  # no "-0.0"
            f"{rep.max_rotor_speed_rad_s:.1f} rad/s"
            + (f" ({rep.reason})" if rep.reason else ""))
        lines += _world_lines(result)
        lines += route_lines(result)
        for w in rep.warnings:
            lines.append(f"warning        {w}")
        failed = [k for k, ok in rep.checks.items() if not ok]
        if failed:
            lines.append(f"               failed checks: {', '.join(failed)}")
        opt = v.get("optimality")
        if opt:
            pg = (opt.get("projected_gradient") or {}).get("control")
            ref = opt.get("reference_gradient_at_zero_input", {}).get("control")
            text = [] if pg is None else [
                f"control's projected gradient (eq. 18, 0 at an optimum) {pg:.3g}"
                + (f", {ref:.3g} at u = 0" if ref else "")]
            g, allowed = v.get("end_time_dJ_dT_J_s"), v.get("end_time_dJ_dT_allowed_J_s")
            if g is not None and allowed is not None:  # the end-time condition was checked
                text.append(f"end time dJ*/dT {g:.3g} J/s (allowed +-{allowed:.3g})")
            if text:
                lines.append("optimality     " + "; ".join(text))
            if "costate_rel_difference" in opt:
                lines.append(_costate_line(opt["costate_rel_difference"],
                                           opt.get("costate_scale", {})))
    if result.objective_J is not None and result.problem.get("terminal_weight"):
        lines.insert(2, f"objective      {result.objective_J:.4f} J (energy + terminal "
                        f"penalty, alpha = {result.problem['terminal_weight']:g})")
    lines[2:2] = _objective_lines(result)
    if result.battery:
        lines += _battery_lines(result.battery)
    lines.append(f"success        {result.success}")
    return "\n".join(lines)


def _free_goal_states(result) -> tuple:
    """The end states a result's time mode leaves free (a max-range flight: x, y along its
    heading), () for a fixed end: its goal is then the guess's end, not a target."""
    from ..problems.modes import mode_class, mode_kinds
    kind = result.problem.get("kind") if isinstance(result.problem, dict) else None
    if kind not in mode_kinds():
        return ()
    return tuple(getattr(mode_class(kind), "free_goal_states", ()))


def _goal(goal):
    """The goal [m] to the millimetre (a max-range flight's end is computed: 3421.0734...),
    as a list, as the result holds it."""
    if goal is None:
        return None
    return [round(float(c), 3) + 0.0 for c in goal]  # + 0.0: no "-0.0"


def _objective_lines(result) -> list:
    """What was minimised when it is not the motors' energy (``--minimize battery-charge``):
    the energy line above is then the flight's, not the objective."""
    plan = result.problem.get("battery") or {}
    if plan.get("objective") != "battery-charge":
        return []
    charge = (result.battery or {}).get("charge_drawn_As")
    return ["minimised      the charge drawn from the pack (--minimize battery-charge)"
            + (f", {charge:.1f} A s" if charge is not None else "")
            + "; the energy above is that flight's, not the objective"]


def _avionics_note(result) -> str:
    """The avionics' share of the energy, when the vehicle has a constant draw."""
    p = result.problem.get("avionics_power_W")
    return f", of it {p * result.tf_s:.2f} J avionics ({p:g} W)" if p else ""


def _battery_lines(b: dict) -> list:
    """The KiBaM's wells (``--battery``) and the circuit's charge, voltage and energy (the
    battery terms' block)."""
    lines = []
    if "y1_start_As" in b:
        lines.append(f"battery        y1 {b['y1_start_As']:.0f} -> {b['y1_end_As']:.0f} A s, "
                     f"discharge {b['discharge_percent']:.2f} %"
                     + (f"; circuit {b['final_soc_pct']:.1f} % left, lowest "
                        f"{b['min_voltage_V']:.2f} V" if "final_soc_pct" in b else ""))
    if "charge_drawn_As" in b:
        lines.append(f"battery        {b['start_soc_pct']:.1f} -> {b['final_soc_pct']:.2f} % "
                     f"charge ({b['charge_drawn_As']:.1f} A s drawn), lowest "
                     f"{b['min_voltage_V']:.2f} V under load; {b['battery_energy_J']:.1f} J "
                     f"out of the cells for {_load_words(b)} "
                     f"({b['cells']}S, {b['R_internal_Ohm']:g} Ohm)")
    floor = b.get("plan_min_voltage_V")  # a flown flight's block (track) has the plan's
    if floor is not None and b["min_voltage_V"] < floor - b.get("plan_min_voltage_slack_V", 0.0):
        lines.append(f"note           the flown pack's lowest voltage {b['min_voltage_V']:.4f} V "
                     f"is {1e3 * (floor - b['min_voltage_V']):.1f} mV below the plan's "
                     f"--min-voltage {floor:g} V")
    reserve = b.get("plan_reserve_pct")
    if reserve is not None and b["final_soc_pct"] < reserve - 0.005:  # (as printed)
        lines.append(f"note           the flown pack ends at {b['final_soc_pct']:.2f} % charge, "
                     f"{reserve - b['final_soc_pct']:.2f} points below the plan's --reserve "
                     f"{reserve:g} %")
    if b.get("motor_voltage_over_pack_V", 0.0) > 0:  # either block (--battery's too)
        lines.append(f"note           the motors need up to {b['max_motor_voltage_V']:.1f} V "
                     f"(e = R i + K_E w), {b['motor_voltage_over_pack_V']:.1f} V above the "
                     "pack's terminal voltage: not flyable on this pack (the check "
                     "motor_voltage fails)")
    return lines


def _load_words(b: dict) -> str:
    """Where the pack's load went: the motors' energy and the avionics' apart (a block
    written before ``avionics_energy_J`` counted both as the motors')."""
    av = b.get("avionics_energy_J")
    if av is None:
        return f"{b['motor_energy_J']:.1f} J to the motors and avionics"
    return f"{b['motor_energy_J']:.1f} J to the motors" + (
        f" + {av:.2f} J avionics" if av > 0 else "")


def after_the_limit(result) -> str:
    """What a --time-limit does not bound, said beside its stop: the limit is the solves'
    budget; building the program before them and verifying the last iterate after them
    run on (their wall times, where the result has them)."""
    build = result.extra.get("build_and_guess_time_s")
    verify = result.extra.get("verification_time_s")
    if not verify:
        return ""
    return (f"; the limit bounds the solves ({result.solve_time_s:.2f} s of solving), not "
            + (f"building the program ({build:.2f} s) or " if build else "")
            + f"the verification of the last iterate that followed ({verify:.2f} s)")


def _passes_note(result) -> str:
    notes = [f"{q['iterations']} before bounding {result.extra.get('between_knot_bounds')} "
             "intervals between knots" for q in result.extra.get("passes", [])[:1]]
    if result.extra.get("regenerating_start"):
        notes.append(f"{result.extra['regenerating_start']['iterations']} for the "
                     "regenerating flight first")
    if result.extra.get("fixed_time_start"):
        notes.append(f"{result.extra['fixed_time_start']['iterations']} at fixed time first")
    c = result.extra.get("coarse")
    if c:
        notes.append(f"{c['iterations']} on {c['knots']} knots first")
    q = result.extra.get("scaled_retry")
    if q:
        notes.append(f"{q['iterations']} with the objective scaled by "
                     f"{q['objective_scale']:g}, not converged either")
    u = result.extra.get("unscaled")
    if u:
        notes.append(f"{u['iterations']} unscaled first, not converged; then the objective "
                     f"scaled by {result.extra.get('objective_scale', 0):g}")
    return f" (+ {'; '.join(notes)})" if notes else ""


def mesh_table(rows) -> str:
    """The mesh study as text: knots, energy, re-simulated energy, change, verified."""
    lines = [f"{'knots':>6s} {'energy_J':>12s} {'resimulated_J':>14s} {'change_J':>10s} verified"]
    previous = None
    for r in rows:
        change = "" if previous is None else f"{r['energy_J'] - previous:10.3f}"
        lines.append(f"{r['knots']:6d} {r['energy_J']:12.3f} {r['energy_resimulated_J']:14.3f} "
                     f"{change:>10s} {r['success']}")
        previous = r["energy_J"]
    return "\n".join(lines)


def thrust_torque_summary(r) -> str:
    """A ganchaudhuri OCP-II (thrust/torque inputs) result, with the recovered rotors."""
    e = r.extra
    accel = ("" if e["rotor_accel_limit"] is None
             else f" (limit {e['rotor_accel_limit']:g})")
    return (f"vehicle        {r.vehicle}   problem OCP-II thrust/torque inputs   goal "
            f"{r.problem.get('goal')} m\n"
            f"energy         {r.energy_J:.2f} J (eq. 9, no acceleration term); full model on "
            f"the recovered rotors {e['energy_full_model_J']:.2f} J\n"
            f"end time       {r.tf_s:.4f} s\n"
            f"solver         {r.solver_name}: {r.solver_status}, {r.iterations} iterations, "
            f"{r.solve_time_s:.2f} s ({r.knots} knots)\n"
            f"rotors (eq. 2) max speed {e['recovered_rotor_speed_max']:.1f} rad/s (limit "
            f"{e['rotor_speed_limit']:g}), max |accel| {e['recovered_rotor_accel_max']:.0f} "
            f"rad/s^2{accel}\n"
            f"success        {r.success}")


def baseline_summary(r) -> str:
    """A closed-loop sliding-mode flight (morbidi2016 Sect. IV-A)."""
    v = r.verification
    return (f"vehicle        {r.vehicle}   closed-loop sliding-mode baseline   goal "
            f"{r.problem['goal']} m\n"
            f"energy         {r.energy_J:.2f} J  ({r.energy_J / 1e3:.4f} kJ, motors' e*i)\n"
            f"end            {r.solver_status}; final yaw {v['final_yaw_rad']:.3f} rad; rotor "
            f"speed {round(v['min_rotor_speed_rad_s'], 1) + 0.0:.1f}.."
            f"{v['max_rotor_speed_rad_s']:.1f} rad/s\n"
            f"simulation     {r.solve_time_s:.2f} s\n"
            f"success        {r.success}")


def _world_lines(result) -> list:
    """The world and how the flight keeps clear of it (interpolant, and the replay)."""
    w, v = result.problem.get("world") or {}, result.verification
    parts = []
    if w.get("floor") is not None:
        lowest = round(w["floor"] + v.get("floor_min_margin_m", 0.0), 3) + 0.0  # no "-0.000"
        parts.append(f"floor z >= {w['floor']:g} m (lowest {lowest:.3f} m)")
    if w.get("geofence") is not None:
        spare = round(v.get("geofence_min_margin_m", float("nan")), 3) + 0.0
        parts.append(f"geofence walls kept at the clearance with {spare:.3f} m to spare")
    lines = [f"world          {'; '.join(parts)}"] if parts else []
    obstacles = w.get("obstacles") or []
    if obstacles and "min_clearance_m" in v:
        lines.append(
            f"clearance      {len(obstacles)} obstacle{'s' if len(obstacles) > 1 else ''}: "
            f"least {v['min_clearance_m']:.3f} m (required {v['required_clearance_m']:.3f} m) "
            f"from the {v['min_clearance_obstacle']}; open loop {v['min_clearance_replay_m']:.3f}"
            " m")
        sides = ", ".join(f"{side} {i + 1}" for i, side in enumerate(v.get("obstacle_sides", [])))
        route = result.extra.get("guess_route_m")
        lines.append(f"               passes the obstacles: {sides}"
                     + (f" (guess routed through {len(route)} corner"
                        f"{'s' if len(route) > 1 else ''})" if route else ""))
    return lines


def route_lines(result) -> list:
    """The candidate routes (``--routes``): each one's sides, energy, end time, whether it
    verified and why it was dropped."""
    cands = result.extra.get("route_candidates")
    if not cands:
        return []
    choice = result.extra.get("route_choice", {})
    lines = [f"routes         {len(cands)} candidate{'s' if len(cands) > 1 else ''} "
             f"({'default' if choice.get('default') else 'asked'} {choice.get('asked')}; "
             f"{choice.get('workers')} worker"
             f"{'s' if choice.get('workers', 1) > 1 else ''}, "
             f"{choice.get('wall_time_s', float('nan')):.1f} s): chosen "
             f"{choice.get('chosen')}, " + ("the lowest verified energy" if result.success
                                             else "the shortest route (none verified)")]
    for c in cands:
        if c.get("status") == "screened out":
            energy, state = f"{c['screen_energy_J']:.2f} J on {c['knots']} knots", "not solved"
        else:
            energy = "no result" if c["energy_J"] is None else (
                f"{c['energy_J']:.2f} J in {c['tf_s']:.2f} s")
            state = "verified" if c["success"] else "not verified"
        why = "chosen" if c["chosen"] else f"dropped: {c['dropped']}"
        where = c.get("flight") or c["route"]
        lines.append(f"  {c['index']}  {where}: {energy}, {state}; {why}")
    return lines


def _iterations(result) -> str:
    """"N iterations", or what the solver did not say (SNOPT reports none); under a cap
    (--max-iter, --time-limit) with the total over every solve of the command when it
    ran more than this one."""
    if result.iterations is None:
        return "iterations not reported by the solver"
    extra = getattr(result, "extra", None) or {}
    total, solves = extra.get("iterations_total"), extra.get("solves", 1)
    capped = "iteration_budget" in extra or extra.get("budget_reached")
    if total is None or not capped or (solves <= 1 and total == result.iterations):
        return f"{result.iterations} iterations"
    return (f"{result.iterations} iterations ({total} in all over {solves} "
            f"solve{'s' if solves != 1 else ''})")


COSTATE_TOL = 0.05  # collocation costates vs the RK4 adjoint, relative (2 % at 401 knots)


def _costate_line(rel: dict, scale: dict) -> str:
    """The collocation costates against the adjoint, per state, with a stated tolerance
    (a diagnosis of the multipliers, not a verification check: they converge with the
    mesh); a state whose adjoint is ~0 next to the largest (1e-3 of it) is said so."""
    tiny = 1e-3 * max(scale.values(), default=0.0)
    zero = [name for name in rel if scale.get(name, 1.0) < tiny]
    compared = {name: r for name, r in rel.items() if name not in zero}
    parts = [f"{name} {100 * r:.1f} %{'' if r <= COSTATE_TOL else ' (beyond)'}"
             for name, r in compared.items()]
    within = sum(r <= COSTATE_TOL for r in compared.values())
    # the count is of the listed states; those not compared are named apart
    return (f"costates       a diagnosis, not a check (they converge with the mesh): "
            f"collocation vs RK4 adjoint within {100 * COSTATE_TOL:g} % for {within} of "
            f"{len(parts)} states ({', '.join(parts)})"
            + (f"; adjoint ~0, not compared: {', '.join(zero)}" if zero else ""))
