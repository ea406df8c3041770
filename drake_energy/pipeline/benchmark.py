"""The Rehberg et al. 2023 benchmark's problems solved and checked (method ``rk4``): the
RK4 program of :mod:`drake_energy.transcription.rk4` on the package's exact-Hessian IPOPT,
then the benchmark's own success test re-implemented independently
(:mod:`drake_energy.verification.rehberg`)."""

from __future__ import annotations

import dataclasses

from ..core.errors import InputError, Interrupted
from ..core.progress import stage
from ..core.session import CancelToken
from ..problems.benchmark import BenchmarkProblem
from ..transcription.rk4 import BenchmarkSolution, solve_benchmark
from ..transcription.rk4_guess import default_guesses
from ..verification.rehberg import check


def solve_rk4(problem: BenchmarkProblem, guess=None, settings=None,
              guess_name: str | None = None, *, token: CancelToken | None = None,
              lifted: bool | None = None) -> BenchmarkSolution:
    """Solve ``problem`` (from ``guess``: (x, u), default the package's) and check it:
    ``solution.checks`` is the success test's report, ``checks["success"]`` its verdict
    (False too when IPOPT did not converge).

    The package's default is :func:`~drake_energy.transcription.rk4_guess.default_guesses`:
    where it gives several starts (a flip), each is solved and checked, and the solution is
    the cheapest that passes the test (else the cheapest); its ``starts`` lists them all,
    its times are the sums over them, ``iterations`` the chosen start's.

    ``token`` (default a new one): the session's ``CancelToken``, in the registry the
    command line's Ctrl-C cancels while a start is solved; cancelled, IPOPT stops after
    its iteration and :class:`~drake_energy.core.errors.Interrupted` is raised, naming the
    start it stopped: a stopped start is no solution, and the cheapest of the starts
    solved so far would not be the problem's.  ``lifted``: the RK4 stages as variables
    (:class:`~drake_energy.transcription.rk4.RK4Program`; default its ``LIFTED``)."""
    if not isinstance(problem, BenchmarkProblem):
        raise InputError("the rk4 method solves the Rehberg et al. 2023 benchmark's problems "
                         "(drake-energy reproduce rehberg2023); use --method collocation")
    token = token or CancelToken()
    if guess is not None:
        return _checked(_solved(problem, guess, settings, guess_name, token, "", lifted))
    starts = default_guesses(problem)
    if len(starts) == 1:
        return _checked(_solved(problem, starts[0][1], settings, "default", token, "", lifted))
    solved = []
    for i, (name, g) in enumerate(starts, 1):
        where = f", start {i} of {len(starts)} ({name})"
        with stage(f"start {i} of {len(starts)}: {name}"):
            solved.append(_checked(_solved(problem, g, settings, f"default ({name})", token,
                                           where, lifted)))
    best = min(solved, key=lambda s: (not s.checks["success"], s.cost))
    return dataclasses.replace(
        best, solve_seconds=sum(s.solve_seconds for s in solved),
        build_seconds=sum(s.build_seconds for s in solved),
        starts=[dict(guess=s.guess, cost=s.cost, iterations=s.iterations,
                     success=bool(s.checks["success"]), wall_seconds=s.wall_seconds)
                for s in solved])


def _solved(problem, guess, settings, guess_name, token: CancelToken,
            where: str, lifted: bool | None = None) -> BenchmarkSolution:
    """One start solved in the session of ``token``; Interrupted once it is cancelled
    (``where``: which start, said in its note)."""
    if token.cancelled:
        raise Interrupted(f"rehberg2023 {problem.name}: stopped before its solve{where}")
    with token.running():
        s = solve_benchmark(problem, guess, settings, guess_name, cancel=token,
                            lifted=lifted)
    if token.cancelled:
        raise Interrupted(f"rehberg2023 {problem.name}: its solve{where} was stopped after "
                          f"{s.iterations} IPOPT iterations, unconverged")
    return s


def _checked(s: BenchmarkSolution) -> BenchmarkSolution:
    """``s`` with the benchmark's success test's report in ``s.checks``."""
    problem = s.problem
    s.checks = check(problem, s.x, s.u)
    if not s.converged:
        s.checks["failed"].append(f"solver: {s.status}")
        s.checks["success"] = False
    return s
