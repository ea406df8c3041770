"""The user's caps are the command's (issue 40's trial): --max-iter caps the iterations of
every solve a command runs together (retries, coarse meshes, refinement, candidate routes),
and --time-limit is the command's wall budget, each solve getting what is left of it.  No
test here depends on the clock: the wall budgets used are already spent (a deadline in the
past) or impossible to meet (1 ns)."""

import time

import pytest

from drake_energy.apps import scenarios
from drake_energy.cli import main
from drake_energy.core.session import Budget
from drake_energy.pipeline import Planner
from drake_energy.transcription import SolveOptions

pytestmark = pytest.mark.fast


def test_a_budget_caps_each_solve_at_what_is_left():
    b = Budget(10)
    o = SolveOptions(knots=11)
    assert b.limit(o).max_iterations == 10 and b.reached is None
    b.spend(7)
    assert b.limit(o).max_iterations == 3 and b.remaining_iterations() == 3
    b.spend(3)
    assert b.reached == "iterations" and b.limit(o).max_iterations == 0
    assert Budget().limit(o) is o  # no budget: the options as they are
    late = Budget(seconds=5.0, deadline=time.monotonic() - 1.0)  # spent already
    assert late.reached == "time" and late.limit(o).time_limit_s == pytest.approx(1e-3)


def test_the_iterations_of_every_solve_count_against_one_cap():
    """A coarse start, the asked mesh, a refinement (three solves): the total is all their
    iterations; a cap two below it stops the last solve two short (the solves before it
    as without a cap), the total at the cap, not a success."""
    problem = scenarios.scenario1()
    free = Planner(problem, SolveOptions(knots=21, coarse_knots=11)).solve()
    each = free.extra["iterations_each"]
    assert free.success and len(each) == free.extra["solves"] >= 3
    assert free.extra["iterations_total"] == sum(each) and "budget_reached" not in free.extra
    assert [row["iterations"] for row in free.extra["mesh_history"]] == each[-2:]
    cap = sum(each) - 2
    capped = Planner(problem, SolveOptions(knots=21, coarse_knots=11,
                                           iteration_budget=cap)).solve()
    assert capped.extra["iterations_each"] == each[:-1] + [each[-1] - 2]
    assert capped.extra["iterations_total"] == cap
    assert capped.extra["budget_reached"] == "iterations" and not capped.success
    assert "Maximum_Iterations_Exceeded" in capped.solver_status


def test_max_iter_is_the_commands_total_and_says_the_limit_was_reached(capsys):
    """--max-iter 3 once retried with the objective scaled and printed "3 iterations" for
    6 spent; now the retry has nothing left, and the limit is said (exit 1)."""
    assert main(["solve", "--knots", "21", "--max-iter", "3"]) == 1
    out, err = capsys.readouterr()
    assert "solving again with the objective scaled" not in err
    assert "limit reached  the iteration cap (--max-iter) is spent: 3 iterations over 1 " \
           "solve" in out
    assert err.strip().splitlines()[-1].startswith(
        "drake-energy: error: the iteration limit was reached (--max-iter): 3 iterations "
        "over 1 solve (status kIterationLimit")


@pytest.mark.fast
def test_a_time_stop_says_what_the_limit_did_not_bound(tmp_path, capsys):
    """solve --max-range --time-limit 5 took 27.8 s: 4.85 s of solving, then 14.83 s
    verifying the last iterate (a replay that strays 8.9 km), said nowhere.  The limit
    bounds the solves; the stop now says what ran on after it, with the result's times."""
    from drake_energy import Result
    out = tmp_path / "r.json"
    assert main(["solve", "--knots", "21", "--time-limit", "1e-9", "--out", str(out)]) == 1
    printed, err = capsys.readouterr()
    r = Result.load(out)
    assert r.stopped_by_time and r.extra["verification_time_s"] > 0
    said = (f"the limit bounds the solves ({r.solve_time_s:.2f} s of solving), not building "
            f"the program ({r.extra['build_and_guess_time_s']:.2f} s) or the verification of "
            f"the last iterate that followed ({r.extra['verification_time_s']:.2f} s)")
    assert said in printed and said in err.strip().splitlines()[-1]


def test_help_says_the_caps_are_the_commands(capsys):
    with pytest.raises(SystemExit):
        main(["solve", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--time-limit S the command's wall-time budget [s]: every solve it runs" in text
    assert "cap on the solver's iterations in all" in text


def test_a_route_candidate_gets_what_is_left_of_the_commands_time():
    """A candidate's job carries the command's end (the host's monotonic clock, the same in
    every worker process): dispatched after it, its solve stops at once, by time."""
    from drake_energy.apps.routes import RouteJob, run_route_job
    from drake_energy.outputs.results import Result
    job = RouteJob(scenarios.scenario1(), SolveOptions(knots=21), None, (), screen=True,
                   deadline=time.monotonic() - 1.0)
    r = Result.from_dict(run_route_job(job)["result"])
    assert "WallTime" in r.solver_status and not r.solver_converged
    assert r.extra["budget_reached"] == "time"


README_INDIRECT = ["solve", "--vehicle", "planar-morbidi2021", "--start", "0", "0", "--goal",
                   "2", "10", "--free-time", "--tf-min", "2.2", "--tf-max", "10", "--method",
                   "indirect"]


def test_the_indirect_method_spends_the_commands_iterations(capsys):
    """The README's indirect command under --max-iter 3 ran 8637 iterations and exited 0:
    now its Algorithm 1 iterations (the accepted projected-gradient steps its summary
    counts) spend the cap, and the limit is said, exit 1."""
    assert main(README_INDIRECT + ["--max-iter", "3"]) == 1
    out, err = capsys.readouterr()
    assert "3 iterations, " in out and "stopped by the iteration cap (--max-iter 3" in out
    assert "limit reached  the iteration cap (--max-iter) is spent: 3 iterations over 1 " \
           "solve" in out
    assert "success        False" in out
    assert err.strip().splitlines()[-1].startswith(
        "drake-energy: error: the iteration limit was reached (--max-iter): 3 iterations "
        "over 1 solve")


def test_an_indirect_session_counts_every_inner_run_against_one_cap():
    """A fixed end time runs Algorithm 1 over the alpha continuation's five weights: the
    cap is their total, whichever run spends it; spent, not a success."""
    from drake_energy.methods.indirect import IndirectOptions, solve_indirect
    problem = scenarios.planar_case(3, "compare")
    for cap in (1, 7, 40):
        r = Planner(problem, SolveOptions(iteration_budget=cap), method="indirect").solve()
        assert r.extra["iterations_total"] == r.iterations == cap, cap
        assert r.extra["budget_reached"] == "iterations" and not r.success
        assert "iteration_budget" in r.solver_status
    r = solve_indirect(problem, IndirectOptions(iteration_budget=7), verify=False)
    assert r.extra["iterations_spent"] == r.iterations == 7 and not r.solver_converged
    assert sum(s["iterations"] for s in r.extra["alpha_continuation"]) == 7


def test_a_route_share_spends_all_that_is_left():
    """3 iterations over 2 candidate routes were 1 and 1 (integer division: one unspent,
    the poles scene's "2 in all"); now the first parts get the remainder."""
    from drake_energy.apps.routes import _share
    o = SolveOptions(knots=21)
    for left, parts in ((3, 2), (1, 2), (7, 3), (6, 3), (0, 2)):
        shares = [_share(Budget(left), o, parts, k).iteration_budget for k in range(parts)]
        assert sum(shares) == left and max(shares) - min(shares) <= 1, (left, parts)
    assert _share(Budget(), o, 2, 1) is o
