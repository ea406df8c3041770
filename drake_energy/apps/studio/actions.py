"""The studio's buttons that act on the shown flight: save it, fly it in closed loop."""

from __future__ import annotations

from ...core.errors import InputError
from ...core.units import distance


def save(session) -> None:
    """Write the shown flight to ``save_dir/studio-N.json`` (verified first)."""
    with session.lock:
        flight = session.flights.current
    if flight is None:
        return
    if not flight.verified and flight.result.verification is None:
        session.work.verify(flight.result, flight.problem)
        with session.lock:
            flight.checked()
    session.save_dir.mkdir(parents=True, exist_ok=True)
    n = len(session.saved) + 1
    while (session.save_dir / f"studio-{n}.json").exists():
        n += 1
    path = session.save_dir / f"studio-{n}.json"
    flight.result.save(path)
    session.saved.append(path)
    session.say(saved=str(path))


def fly(session) -> None:
    """Fly the shown flight in closed loop (TVLQR, the plan's air) and play plan and flight
    side by side: the flown drone beside its plan's ghost."""
    from ...flight.tracking import track
    result = session.result
    if result is None:
        return
    session.say(busy="flying it in closed loop")
    try:
        flown = track(result)
    except InputError as e:
        session.say(message=f"fly it: {e}", busy="")
        return
    session.view.draw_flown(flown)
    e = flown.extra
    session.say(busy="", flown=(
        f"flown in closed loop (blue): {flown.energy_J:.1f} J, ends "
        f"{distance(e['terminal_error_m'])} from the plan's end, tracks it within "
        f"{distance(e['max_tracking_error_m'])} (Open Controls > Animations: play)"))
