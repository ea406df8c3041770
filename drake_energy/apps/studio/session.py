"""The studio's rounds in the Meshcat thread: read the page, then solve and draw a changed
request, or verify the flight drawn last, or refine its mesh."""

from __future__ import annotations

import dataclasses
import time

from ...core.errors import InputError
from .actions import fly, save
from .controls import Controls, with_press, with_values
from .flights import Flight, Flights
from .readout import FAILED, VERIFYING, path_points
from .work import Work


class Session:
    """The state the rounds change: the ``work`` (solves), the ``flights`` drawn, the
    ``requested`` controls, the ``view`` (set in the Meshcat thread), the slider solves'
    ``timing``; ``lock`` guards what the read-out reads, ``say(**state)`` updates it."""

    def __init__(self, base, work: Work, flights: Flights, requested: Controls, vehicles,
                 lock, say, save_dir):
        self.base, self.work, self.flights, self.requested = base, work, flights, requested
        self.vehicle_names, self.lock, self.say, self.save_dir = vehicles, lock, say, save_dir
        self.view = None
        self.unsolved = False  # the requested controls' solve was stopped
        self.timing: list = []  # per slider solve: see Studio.timings
        self.saved: list = []

    @property
    def result(self):
        with self.lock:
            return None if self.flights.current is None else self.flights.current.result

    def round(self, pending: list) -> bool:
        """One round: the API's ``pending`` requests, then the page's; False: nothing to do."""
        view = self.view
        seen_at = time.perf_counter()
        presses = []
        for kind, value in pending:
            if kind == "set":
                view.move(value)
            else:
                presses.append(value)
        values, changed, clicked = view.read()
        presses += clicked
        request = with_values(self.requested, values, changed) if changed else self.requested
        if changed == {"selected"}:  # a new selection: its sliders, no solve
            self._select(request)
            return True
        if "undo" in presses:
            return self._undo()
        full = "solve" in presses
        shown = self.flights.current
        path = path_points(shown.result) if shown is not None else None
        for key in presses:
            try:
                request = with_press(request, key, self.vehicle_names, path,
                                     self.base.start)
            except InputError as e:
                self.say(message=str(e))
        if request != self.requested or full or "first" in presses or self.unsolved:
            if (request.obstacles, request.selected) != (self.requested.obstacles,
                                                         self.requested.selected):
                request = self._select(request, draw=False)
            self.requested = request
            self.unsolved = True  # until its solve ends (a newer request may stop it)
            self._solve(request, full=full, seen_at=seen_at)
            self.unsolved = False
        if "fly" in presses:
            fly(self)
        if "save" in presses:
            save(self)
        if presses or changed:
            return True
        return self.check()

    def check(self) -> bool:
        """Verify the flight drawn last, or refine its mesh; False: nothing to do."""
        flight = self.flights.current
        if flight is None or not (flight.status == VERIFYING or (
                flight.status == FAILED and flight.refining)):
            return False
        if flight.status == VERIFYING:
            self.say(busy="verifying")
            self.work.verify(flight.result, flight.problem)
            with self.lock:
                flight.checked()
                flight.refining = flight.status == FAILED and self.work.can_mend(
                    flight.result)
            self.say(busy="refining the mesh" if flight.refining else "")
        else:
            refined = self.work.refine(flight.result, flight.problem)
            with self.lock:
                flight.refining = False
                if refined.success:  # else the flight stays shown as not verified
                    self.flights.mend(refined)
            self.say(busy="", message="" if refined.success else
                     f"a finer mesh ({refined.knots} knots) did not verify it either")
        self.view.draw(self.flights, self.requested)
        return True

    def _select(self, request: Controls, draw: bool = True) -> Controls:
        """The request with its selection within its obstacles, shown on the sliders."""
        n = len(request.obstacles)
        request = dataclasses.replace(request, selected=min(request.selected, max(n - 1, 0)))
        self.requested = request
        self.view.show_controls(request)
        if draw:
            self.view.draw_world(request, self.result)
        return request

    def _solve(self, request: Controls, *, full: bool, seen_at: float) -> None:
        """Solve ``request`` warm from the shown flight and draw it (verified after), or say
        why not and keep the shown flight."""
        self.say(busy="solving (verified, refined)" if full else "solving")
        start, cpu = time.perf_counter(), time.process_time()
        try:
            problem = self.work.problem(request)
            r = self.work.solve(problem, self.result, full=full)
        except InputError as e:
            return self._refuse(str(e))
        if not r.solver_converged:
            return self._refuse(f"the solver did not converge ({r.solver_status}); kept the "
                                "last good flight")
        flight = Flight(request, problem, r)
        if full:
            flight.checked()
        with self.lock:
            self.flights.show(flight)
        self.say(message="", busy="" if full else "verifying")
        self.view.draw(self.flights, request)
        drawn = time.perf_counter()
        if not full:
            with self.lock:
                self.timing.append((drawn - seen_at, drawn - start,
                                    time.process_time() - cpu, r.iterations))

    def _refuse(self, reason: str) -> None:
        """Say why a request is refused and go back to the shown flight's controls (on the
        sliders too): a refused value left set (an end time of 0.5 s) refused every later
        button (an obstacle added, another vehicle) with its old reason."""
        self.say(message=reason, busy="")
        shown = self.flights.current
        if shown is not None:
            self.requested = shown.controls
            self.view.show_controls(shown.controls)
        self.view.draw_world(self.requested, self.result)

    def _undo(self) -> bool:
        self.unsolved = False
        shown = self.flights.current
        if shown is not None and self.requested != shown.controls:  # a stopped request
            self.requested = shown.controls  # back to the flight shown
            self.say(message="")
            self.view.show_controls(shown.controls)
            self.view.draw_world(shown.controls, shown.result)
            return True
        with self.lock:
            if not self.flights.undo():
                self.say(message="nothing to undo")
                return True
            self.requested = self.flights.current.controls
        self.say(message="")
        self.view.show_controls(self.requested)
        self.view.draw(self.flights, self.requested)
        return True
