"""``drake-energy reproduce PAPER``: solve a paper's cases, write report.md and figures."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

from . import scenarios
from ..core.errors import InputError, Interrupted
from ..core.progress import checkpoint, said, stage


@dataclass
class Case:
    """One row of a report: what is solved and what the paper printed."""

    name: str
    problem: object
    paper: str  # the published value, as printed
    paper_energy_J: float | None = None
    paper_tf_s: float | None = None
    knots: int = 101
    solver: str = "ipopt"
    compare: str = "energy"  # which number to set against the paper: "energy" or "tf"


def morbidi2016_cases(quick: bool) -> list[Case]:
    m = scenarios.MORBIDI2016
    knots = 101  # the 5 cm terminal check needs about 101 knots on these 20 s flights
    cases = [Case("scenario 1 [4,5,6]", scenarios.scenario1(), "26.2372 kJ",
                  m["scenario1_energy"].value, 20.0, knots),
             Case("scenario 2 (1.0 kg)", scenarios.scenario2(), "20.5513 kJ",
                  m["scenario2_energy"].value, 20.0, knots)]
    if not quick:
        cases += [Case(f"scenario 1 {list(g)}", scenarios.scenario1(g), "(Fig. 3)", None, 20.0,
                       knots) for g in scenarios.scenario1_vertices() if g != (4.0, 5.0, 6.0)]
        cases.append(Case("scenario 3 (22 kJ, +-1000 rad/s^2)", scenarios.scenario3(),
                          "tf = 16.7704 s", 22e3, m["scenario3_tf"].value, 61, compare="tf"))
    return cases


def ganchaudhuri_cases(quick: bool) -> list[Case]:
    cases = []
    missions = ("M1", "M4") if quick else ("M1", "M2", "M3", "M4")
    for vehicle in ("q1", "q2"):
        for name in missions:
            energy, tf = scenarios.GANCHAUDHURI_TABLE3[name][1][vehicle]
            cases.append(Case(f"{name} on {vehicle.upper()}", scenarios.mission(name, vehicle),
                              f"{energy} J, {tf} s", energy, tf, 61 if quick else 101))
    return cases


PAPERS = {"morbidi2016": morbidi2016_cases, "ganchaudhuri": ganchaudhuri_cases,
          "morbidi2021": None, "rehberg2023": None}


def _verdict(r) -> str:
    v = r.verification
    failed = [k for k, ok in v.get("checks", {}).items() if not ok]
    text = "passed" if v.get("passed") else "failed: " + ", ".join(failed)
    if r.solver_converged is False:
        text += f" (solver not converged: {r.solver_status})"
    return text


def _table2_pair(run):
    """Table II (case, mode) solved direct (101 knots) and indirect; a worker's job."""
    from ..methods.indirect import solve_indirect
    from ..pipeline import SolveOptions, solve
    problem = scenarios.planar_case(*run)
    return solve(problem, SolveOptions(knots=101)), solve_indirect(problem)


def reproduce_morbidi2021(out: Path, *, quick: bool, progress: bool, writing=None) -> Path:
    """Table II, direct (collocation + IPOPT) and indirect (Algorithm 1) side by side."""
    from ..methods.indirect import solve_indirect
    from .sweep import Progress, parallel_map
    from ..pipeline import SolveOptions, solve
    table = scenarios.MORBIDI2021_TABLE2
    runs = ([(1, "t_min"), (4, "t_min")] if quick
            else [(n, m) for n in table for m in ("t_min", "free", "compare")])
    bar = Progress(len(runs) + 1, label=str) if progress else None
    rows, by_key = [], {}
    with stage(f"reproduce morbidi2021: {len(runs)} Table II cases, direct and indirect, "
               "on the worker processes"):
        pairs = parallel_map(_table2_pair, runs, on_result=(
            (lambda pair: bar.update(pair[0].problem.get("name", ""))) if bar else None))
    for (number, mode), (d, i) in zip(runs, pairs):
        by_key[(number, mode)] = (d, i)
        c = table[number]
        paper_T, paper_E = {"t_min": c.fixed_t_min, "free": c.free,
                            "compare": c.fixed_compare}[mode]
        pg = i.extra["projected_gradient"]
        rows.append(
            f"| {c.name} | {mode} | {paper_T:.4f} s, {paper_E:.4f} J | "
            f"{d.tf_s:.4f} s, {d.energy_J:.4f} J ({100 * (d.energy_J / paper_E - 1):+.2f} %) | "
            f"{_verdict(d)} (e*i {d.verification.get('energy_resimulated_J', float('nan')):.3f}"
            f" J) | {i.tf_s:.4f} s, {i.energy_J:.4f} J ({100 * (i.energy_J / paper_E - 1):+.2f}"
            f" %), {i.iterations} it, projected gradient {pg['control']:.2g} | {_verdict(i)} | "
            f"{d.solve_time_s:.2f} s / {i.solve_time_s:.2f} s |")
    # The OpenOCL comparison: case 3, T = 2.5 s, 30 intervals (31 knots).
    ocl = scenarios.planar_case(3, "compare")
    d31 = solve(ocl, SolveOptions(knots=31))
    if bar:
        bar.update("OpenOCL comparison")
    m = scenarios.MORBIDI2021
    lines = ["# Reproduction of morbidi2021 (Table II)", "",
             "Direct: Hermite-Simpson collocation, 101 knots, IPOPT, penalty alpha = 4e5. "
             "Indirect: Algorithm 1 (100 RK4 steps, Barzilai-Borwein trial steps) from u = 0. "
             "Energies are the motors' e*i integral; verification re-simulates with RK5. "
             "Both methods let the rotors spin down at the end (theta and the rotor speeds "
             "are free at T), which the model counts as negative e*i (regeneration; Case 1 "
             "at T_min, which matches the paper to 0.1 %, regenerates about 109 J).", "",
             "| case | T | paper | direct | direct verification | indirect | "
             "indirect verification | solve time direct / indirect |",
             "|---|---|---|---|---|---|---|---|", *rows, "",
             "## OpenOCL comparison (Case 3, T = 2.5 s, 30 intervals)", "",
             "| method | objective J (energy + penalty) |", "|---|---|",
             f"| OpenOCL (paper) | {m['openocl_case3_J'].value} |",
             f"| Algorithm 1 (paper) | {m['algorithm1_case3_J'].value} |",
             f"| ours, DirectCollocation 31 knots + IPOPT | {d31.objective_J:.4f} "
             f"({_verdict(d31)}, {d31.solve_time_s:.2f} s) |"]
    i3 = by_key[(3, "compare")][1] if (3, "compare") in by_key else solve_indirect(ocl)
    lines.append(f"| ours, Algorithm 1 | {i3.objective_J:.4f} |")
    with stage("reproduce morbidi2021: the figures"):  # matplotlib: a few seconds
        if writing:
            writing()
        figures = _table2_figures(out, by_key, d31, i3)
    lines += ["", "Figures: " + ", ".join(f"`{n}`" for n in figures)]
    report = out / "report.md"
    checkpoint()
    report.write_text("\n".join(lines) + "\n")
    return report


def _table2_figures(out, by_key, d31, i3) -> list[str]:
    """planar.png, convergence.png and Fig. 4(b); their names."""
    from ..outputs.plots import plot_convergence, plot_planar
    figures = []
    focus = 2 if (2, "free") in by_key else min(n for n, _ in by_key)
    group = [by_key[(focus, mo)][0] for mo in ("free", "t_min", "compare") if (focus, mo) in by_key]
    plot_planar(group, labels=[f"T = {r.tf_s:.3f} s" for r in group]).savefig(
        out / "planar.png", dpi=110)
    figures.append("planar.png")
    ind = by_key.get((2, "free"), by_key[(focus, "t_min")])[1]
    plot_convergence(ind).savefig(out / "convergence.png", dpi=110)
    figures.append("convergence.png")
    # Fig. 4(b): Case 3, T = 2.5 s, the 30-interval direct solution against Algorithm 1.
    plot_planar([d31, i3], labels=["DirectCollocation, 31 knots", "Algorithm 1"]).savefig(
        out / "case3_direct_vs_indirect.png", dpi=110)
    figures.append("case3_direct_vs_indirect.png")
    return figures


def _ganchaudhuri_sweeps(out: Path) -> list[str]:
    """Figs. 6 and 7 on Q2 (M1 and M4): energy and time against w_max and the accel bound."""
    from ..outputs.plots import plot_sweep
    from .sweep import make_jobs, run_sweep, write_csv
    goals = [scenarios.GANCHAUDHURI_TABLE3[m][0] for m in ("M1", "M4")]
    # 101 knots: at 61 knots M4 misses the 5 cm end check; below ~540 rad/s w_max binds.
    lines = ["", "## Sweeps on Q2 (Figs. 6, 7; 101 knots)", ""]
    for param, values in (("max-rotor-speed", (420.0, 480.0, 540.0, 640.0)),
                          ("max-rotor-accel", (300.0, 450.0, 600.0, 900.0))):
        rows = run_sweep(make_jobs("q2", goals, param, values, knots=101), progress=False)
        stem = "sweep_" + param.replace("-", "_")
        write_csv(rows, out / f"{stem}.csv")
        plot_sweep(rows).savefig(out / f"{stem}.png", dpi=110)
        lines.append(f"- {param}: " + "; ".join(
            f"M({r['goal']}) {r['value']:g}: {r['energy_J']:.1f} J, {r['tf_s']:.2f} s"
            + ("" if r["success"] else " (failed)") for r in rows))
    return lines


def _baseline_rows(results) -> list[str]:
    """The closed-loop sliding-mode baseline against the scenario-1 optimum (Sect. IV-A)."""
    from ..flight.baseline import simulate_baseline
    from ..vehicles.files import phantom2
    optimum = next((r for c, r in results if c.name == "scenario 1 [4,5,6]"), None)
    b = simulate_baseline(phantom2())
    extra = "" if optimum is None else f", {b.energy_J - optimum.energy_J:+.1f} J vs the optimum"
    paper = scenarios.MORBIDI2016["baseline_energy"].value
    return ["", "## Closed-loop baseline (sliding mode + PD, Sect. IV-A)", "",
            "| | paper | ours |", "|---|---|---|",
            f"| energy over 20 s | {paper / 1e3:.4f} kJ (+0.7796 kJ) | {b.energy_J / 1e3:.4f} kJ"
            f"{extra} |",
            f"| end | | {b.solver_status} |", "",
            "Our roll/pitch gains differ from the printed ones (those diverge in this model); "
            "see `drake_energy/flight/baseline.py` for every reading."]


def reproduce(paper: str, out, *, quick: bool = False, progress: bool = True,
              only=None, writing=None) -> Path:
    """Solve the paper's cases; write ``out/report.md`` and figures; return the report path.
    ``only``: the rehberg2023 problems to solve (default all); ``writing``: called before
    the first file is written (the cases solved; the command line's interrupt line then
    no longer says that nothing was written)."""
    writing = writing or (lambda: None)
    if paper not in PAPERS:
        raise InputError(f"unknown paper '{paper}'; known: {', '.join(PAPERS)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if paper == "rehberg2023":
        from .rehberg import reproduce_rehberg2023
        return reproduce_rehberg2023(out, only, progress, writing)
    if paper == "morbidi2021":
        return reproduce_morbidi2021(out, quick=quick, progress=progress, writing=writing)
    rows = _solve_cases(PAPERS[paper](quick), progress)
    results = [(case, r) for case, r, _, _ in rows if r is not None]
    lines = [f"# Reproduction of {paper}", "", *_case_table(rows)]
    if paper == "morbidi2016":
        with stage("the sliding-mode baseline"):
            lines += _baseline_rows(results)
    if paper == "ganchaudhuri" and not quick:
        writing()  # (each sweep's CSV is written when it is solved)
        lines += _ganchaudhuri_sweeps(out)
    with stage("the figures"):
        writing()
        names = _figures(paper, results, out, quick)
    lines += ["", "Figures: " + ", ".join(f"`{n}`" for n in names)]
    report = out / "report.md"
    checkpoint()  # a press that C code swallowed (the figures' C++): no report after it
    report.write_text("\n".join(lines) + "\n")
    return report


def _solve_cases(cases, progress: bool) -> list:
    """(case, result or None, error, seconds) per case, with a progress bar on stderr."""
    from ..pipeline import SolveOptions, solve
    from .sweep import Progress
    bar = Progress(len(cases), label=str) if progress else None
    rows = []
    for case in cases:
        if bar:
            if sys.stderr.isatty():
                sys.stderr.write(f"\rsolving {case.name} ...".ljust(70))
                sys.stderr.flush()
                said(open_line=True)
        start = time.perf_counter()
        try:
            with stage(f"reproduce: {case.name}"):
                r = solve(case.problem, SolveOptions(knots=case.knots, solver=case.solver))
        except InputError as e:  # e.g. SNOPT missing from this Drake build
            rows.append((case, None, str(e), time.perf_counter() - start))
            continue
        if r.extra.get("interrupted"):  # Ctrl-C stopped its IPOPT: the last iterate is
            # no row of the table, and no later case is solved
            raise Interrupted(f"{case.name}: its solve was stopped after {r.iterations} "
                              "IPOPT iterations, unconverged")
        rows.append((case, r, "", time.perf_counter() - start))
        if bar:
            bar.update(f"{case.name}, {case.knots} knots")
    return rows


def _case_table(rows) -> list[str]:
    """The report's table: paper, ours, the difference, the verification, the solver."""
    lines = ["| case | paper | ours: energy | ours: tf | vs paper | verification | solver | "
             "solve time |", "|---|---|---|---|---|---|---|---|"]
    for case, r, error, seconds in rows:
        if r is None:
            lines.append(f"| {case.name} | {case.paper} | - | - | - | not run: {error} | "
                         f"{case.solver} | - |")
            continue
        v = r.verification
        ours, theirs = ((r.energy_J, case.paper_energy_J) if case.compare == "energy"
                        else (r.tf_s, case.paper_tf_s))
        rel = "" if theirs is None else f"{100 * (ours / theirs - 1):+.2f} % {case.compare}"
        lines.append(
            f"| {case.name} | {case.paper} | {r.energy_J:.1f} J | {r.tf_s:.3f} s | {rel} | "
            f"{_verdict(r)} (e*i energy {v.get('energy_resimulated_J', float('nan')):.1f} J, "
            f"open-loop end {v.get('terminal_position_error_m', float('nan')):.3f} m, "
            f"{v.get('open_loop_check', '')}) | "
            f"{r.solver_name or r.solver}, {r.knots} knots | {seconds:.1f} s |")
    return lines


def _figures(paper: str, results, out: Path, quick: bool) -> list[str]:
    """Paths and state histories (and morbidi2016's xz projection); the file names."""
    from ..outputs.plots import plot_path_3d, plot_states, plot_xz
    names = ["paths.png", "states.png"] + (["xz.png"] if paper == "morbidi2016" else [])
    if paper == "ganchaudhuri" and not quick:
        names += ["sweep_max_rotor_speed.png", "sweep_max_rotor_accel.png"]
    if not results:
        return names
    plot_path_3d([r for _, r in results], labels=[c.name for c, _ in results]).savefig(
        out / "paths.png", dpi=110)
    plot_states(results[0][1]).savefig(out / "states.png", dpi=110)
    if paper == "morbidi2016":
        pair = [r for c, r in results if c.name.startswith(("scenario 1 [4,5,6]",
                                                            "scenario 2"))]
        plot_xz(pair, labels=["1.3 kg", "1.0 kg"][:len(pair)]).savefig(out / "xz.png",
                                                                      dpi=110)
    return names
