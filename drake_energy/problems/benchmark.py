"""The Rehberg et al. 2023 benchmark's discrete problems, declared (layer 4).

Rehberg, Ortiz-Haro, Toussaint, Hoenig, "Comparison of Optimization-Based Methods for
Energy-Optimal Quadrotor Motion Planning", arXiv 2304.14062; the problems are those of
``scripts/optimization/problem_setups.py`` (GitHub ``Zwoelf12/compare_croco_scvx_komo_casadi``,
branch ``feat_croco``, MIT), restated: ``steps`` = 100 states at t_k = k tf / 100 (the last
at 0.99 tf), 99 rotor-force actions held over a step, one RK4 step per action, cost
sum_k sum_i f_ki^2 [N^2] (no dt).  The optimiser's constraints are on the raw quaternion
(the flip's +(0, 1, 0, 0) at step 50 and +(1, 0, 0, 0) at the goal), the benchmark's success
test is sign-invariant in q (:mod:`drake_energy.verification.rehberg`).

:func:`drake_energy.transcription.rk4.solve_benchmark` solves one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.errors import InputError
from ..vehicles.rehberg import CRAZYFLIE20_REHBERG, RehbergCrazyflie
from .terms import term_from_dict, term_to_dict
from .via import ViaState

STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "wx", "wy", "wz")
INPUT_NAMES = ("f1", "f2", "f3", "f4")
INPUT_LABEL = "rotor forces [N]"  # the benchmark's actions: each rotor's thrust
POSITION, QUATERNION = ("x", "y", "z"), ("qw", "qx", "qy", "qz")


def hover_state(position, q=(1.0, 0.0, 0.0, 0.0)) -> tuple:
    """At rest at ``position`` [m] with attitude ``q`` (w, x, y, z)."""
    return tuple(map(float, position)) + (0.0, 0.0, 0.0) + tuple(map(float, q)) \
        + (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class BenchmarkProblem:
    """One of the benchmark's problems: start and goal states (13, the order of
    :data:`STATE_NAMES`), the end time ``tf`` [s], ``vias`` (:class:`ViaState` at steps),
    spheres ``obstacles`` ((cx, cy, cz, r) [m]; kept at r + arm from the centre), the noise
    factor of the benchmark's own initial guesses and which guess type it uses (1: hover at
    the start, identity attitude; 2: positions and attitudes through the vias)."""

    name: str
    x0: tuple
    xf: tuple
    tf: float
    vias: tuple = ()
    obstacles: tuple = ()
    steps: int = 100
    noise: float = 0.01
    guess_type: int = 2
    vehicle: RehbergCrazyflie = field(default=CRAZYFLIE20_REHBERG)

    kind = "rehberg2023"  # class constant: the problem kind in a result file

    def __post_init__(self):
        for what, x in (("start", self.x0), ("goal", self.xf)):
            if len(x) != len(STATE_NAMES) or not np.all(np.isfinite(x)):
                raise InputError(f"benchmark problem '{self.name}': the {what} state needs "
                                 f"{len(STATE_NAMES)} finite numbers, got {x}")
        if not (self.tf > 0 and np.isfinite(self.tf)):
            raise InputError(f"benchmark problem '{self.name}': tf must be > 0 s")
        if self.steps < 2:
            raise InputError(f"benchmark problem '{self.name}': at least 2 steps")
        for v in self.vias:
            v.indices(STATE_NAMES)
            if not 0 <= v.knot < self.steps:
                raise InputError(f"benchmark problem '{self.name}': via at step {v.knot} "
                                 f"outside 0..{self.steps - 1}")

    @property
    def dt(self) -> float:
        """The step [s]: tf / steps (so the last state is at (steps - 1) dt)."""
        return self.tf / self.steps

    @property
    def times(self) -> np.ndarray:
        """The states' times t_k = k dt [s], k = 0..steps-1."""
        return np.arange(self.steps) * self.dt

    def describe(self) -> dict:
        return dict(kind=self.kind, name=self.name, x0=list(self.x0), xf=list(self.xf),
                    tf=self.tf, vias=[term_to_dict(v) for v in self.vias],
                    obstacles=[list(o) for o in self.obstacles], steps=self.steps,
                    noise=self.noise, guess_type=self.guess_type,
                    state_names=list(STATE_NAMES), input_names=list(INPUT_NAMES))

    @classmethod
    def from_dict(cls, d: dict) -> "BenchmarkProblem":
        """The problem :meth:`describe` wrote (the benchmark's vehicle)."""
        if d.get("kind") != cls.kind:
            raise InputError(f"not a {cls.kind} problem: kind {d.get('kind')!r}")
        return cls(name=d["name"], x0=tuple(d["x0"]), xf=tuple(d["xf"]), tf=float(d["tf"]),
                   vias=tuple(term_from_dict(v) for v in d.get("vias", ())),
                   obstacles=tuple(tuple(map(float, o)) for o in d.get("obstacles", ())),
                   steps=int(d.get("steps", 100)), noise=float(d.get("noise", 0.01)),
                   guess_type=int(d.get("guess_type", 2)))


# The nine spheres of obstacle_flight (problem_setups.py), all r = 0.3 m.
_SPHERES = ((-0.8, 0.4, 0.2), (0.0, 0.6, 0.5), (0.8, -0.3, 0.2), (-0.5, 0.2, 1.1),
            (0.0, -0.4, 1.0), (0.5, 1.0, 0.8), (-0.8, -0.8, 1.1), (0.0, 0.4, 1.5),
            (0.8, 0.0, 1.8))

# The five problems (problem_setups.py; tf from optimization_handler.py's setups); the flip
# also defines position vias at steps 45 and 55 that its setup leaves inactive.
PROBLEMS = {p.name: p for p in (
    BenchmarkProblem("simple_flight", hover_state((-0.1, -1.3, 1.0)),
                     hover_state((0.1, 1.3, 1.0)), 2.7),
    BenchmarkProblem("obstacle_flight", hover_state((-0.1, -1.3, 1.0)),
                     hover_state((-0.1, 1.3, 1.0)), 2.7,
                     obstacles=tuple(c + (0.3,) for c in _SPHERES), noise=0.05),
    BenchmarkProblem("recovery_flight",
                     hover_state((0.0, 0.0, 1.0), (0.0436194, -0.9990482, 0.0, 0.0)),
                     hover_state((0.0, 0.15, 1.0)), 1.8, guess_type=1),
    BenchmarkProblem("flip", hover_state((0.0, 0.0, 1.0)), hover_state((0.0, 1.4, 1.0)), 2.7,
                     vias=(ViaState(50, QUATERNION, (0.0, 1.0, 0.0, 0.0)),), guess_type=1),
    BenchmarkProblem("loop", hover_state((0.0, 0.0, 1.0)), hover_state((0.0, 0.0, 1.0)), 6.0,
                     vias=tuple(ViaState(k, POSITION, p) for k, p in (
                         (20, (1.0, 1.0, 1.5)), (40, (-1.0, 1.0, 1.5)),
                         (60, (-1.0, -1.0, 1.5)), (80, (1.0, -1.0, 1.5))))),
)}

# The published costs (sum of squared rotor forces [N^2]) of the benchmark's solutions,
# scripts/data/data_quim/data_quim_yaml/result_<problem>_<SOLVER>.yaml (recomputed from
# their actions to the same digits).  Only CASADI solved this RK4 discretisation: the KOMO
# and SCVX solutions integrate their own steps and fail an RK4 re-integration.  The stored
# simple_flight solutions are of an older 30-step setup and not comparable.
REFERENCE_COSTS = {
    "obstacle_flight": dict(CASADI=2.814692772758465, KOMO=2.813909275175834,
                            SCVX=2.815715037864809),
    "recovery_flight": dict(CASADI=3.264113636571028, KOMO=3.2229197401263585,
                            SCVX=3.3213405525282695),
    "flip": dict(CASADI=3.1092499131690396, KOMO=3.01562560706829, SCVX=3.3120894052023027),
    "loop": dict(CASADI=3.0597501358717047, KOMO=3.060334148192818, SCVX=3.062814568627853),
}


def problem(name: str) -> BenchmarkProblem:
    """The benchmark problem called ``name`` (InputError naming the known ones)."""
    if name not in PROBLEMS:
        raise InputError(f"unknown benchmark problem '{name}'; known: {', '.join(PROBLEMS)}")
    return PROBLEMS[name]
