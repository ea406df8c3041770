"""``drake-energy endurance``: hover time, best-endurance and best-range speeds in steady
level flight, the energy and charge per minute and per km, the maker's figure beside them."""

from __future__ import annotations

import json

from .common import VEHICLE_HELP

DESCRIPTION = ("Steady level flight of a 3D quadrotor with its battery: hover time, the "
               "best-endurance speed (least power) and its time, the best-range speed (most "
               "distance) and its range, energy and charge per minute and per km, down to "
               "--reserve. The drag is the vehicle's [air] drag, else its reference_drag, "
               "else --drag.")


def add_arguments(p) -> None:
    """The ``endurance`` command's arguments."""
    # The default is the one preset whose endurance is measured (its hover flights) and whose
    # pack drives its motors: the Phantom 2's morbidi2016 motors need more than its 3S pack.
    p.add_argument("--vehicle", default="m100",
                   help=VEHICLE_HELP + " (endurance's default: m100, identified from its "
                   "flight logs)")
    p.add_argument("--reserve", type=float, default=0.0, metavar="PCT",
                   help="charge left at landing [%% of capacity], in [0, 100)")
    p.add_argument("--payload", type=float, default=0.0, metavar="KG",
                   help="payload carried [kg], added to the all-up mass")
    p.add_argument("--drag", type=float, nargs=3, metavar=("BX", "BY", "BZ"),
                   help="body-frame linear drag [1/s] (default: the vehicle's drag, else its "
                        "reference_drag)")
    p.add_argument("--power-model", choices=["static", "forward-flight"], default=None,
                   help="the power model (default: the vehicle file's power_model; "
                   "forward-flight needs its [forward_flight] table)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead")


def check(args) -> None:
    """The numbers and the vehicle file, before scipy's solvers run (a nan drag ended in
    scipy's "function value is NaN" traceback)."""
    from . import checks as c
    from ..vehicles.files import get_vehicle
    import math

    from ..core.errors import InputError
    if not (math.isfinite(args.reserve) and 0.0 <= args.reserve < 100.0):
        raise InputError(f"the reserve (--reserve) must be a percentage in [0, 100), got "
                         f"{c._say(args.reserve)}")
    if not (math.isfinite(args.payload) and 0.0 <= args.payload <= 1e4):
        raise InputError(f"the payload (--payload) must be >= 0 kg (and at most 10000), got "
                         f"{c._say(args.payload)}")
    for v in args.drag or ():
        c.nonnegative("--drag", v, "1/s", hi=1e3)
    get_vehicle(args.vehicle)


def run(args) -> int:
    from ..performance.endurance import endurance
    from ..vehicles.files import get_vehicle
    vehicle = get_vehicle(args.vehicle)
    if args.power_model:
        vehicle = vehicle.with_power_model(args.power_model)
    e = endurance(vehicle, reserve_pct=args.reserve,
                  payload_kg=args.payload, drag=args.drag)
    if args.json:
        print(json.dumps(e.to_dict()))
        return 0
    for line in table(e):
        print(line)
    return 0


def _minutes(s: float) -> str:
    return f"{s:.0f} s ({s / 60:.1f} min)"


def table(e) -> list:
    """The readable table of an :class:`~drake_energy.performance.endurance.Endurance`."""
    ref = e.reference
    rows = [
        ("vehicle", f"{e.vehicle}, {e.mass_kg:g} kg all-up (payload {e.payload_kg:g} kg, at "
                    f"most {e.max_payload_kg:.3g} kg)"),
        ("battery", f"{e.battery_model}, down to a {e.reserve_pct:g} % reserve"),
        ("drag", f"{' '.join(f'{c:g}' for c in e.drag_1_s)} 1/s ({e.drag_source})"),
        ("hover", f"{e.hover_power_W:.1f} W, {_minutes(e.hover_time_s)}"
                  + (f" (avionics {e.avionics_power_W:g} W)" if e.avionics_power_W else "")),
        ("best endurance", f"{e.best_endurance_speed_m_s:.2f} m/s, "
                           f"{e.best_endurance_power_W:.1f} W, "
                           f"{_minutes(e.best_endurance_time_s)}"),
        ("best range", "unbounded without drag (--drag)" if e.best_range_m is None else
         f"{e.best_range_speed_m_s:.2f} m/s, {e.best_range_power_W:.1f} W, "
         f"{e.best_range_m / 1000:.3g} km in {_minutes(e.best_range_time_s)}"),
        ("fastest level flight", "-" if e.max_speed_m_s is None else
         f"{e.max_speed_m_s:.2f} m/s"),
        ("per minute", f"{e.energy_per_min_J:.0f} J, {e.charge_per_min_As:.1f} A s "
                       "(at the best-endurance speed)"),
        ("per km", "-" if e.energy_per_km_J is None else
         f"{e.energy_per_km_J:.0f} J, {e.charge_per_km_As:.1f} A s (at the best-range speed)"),
        ("lowest voltage", f"{e.min_voltage_V:.2f} V ("
         + ("hover" if e.best_range_m is None else "best range")
         + f"; ends at the {e.ended_by})"),
        ("maker's figure", "none cited" if ref is None else
         f"{ref['flight_time_min']:g} min ({ref['source']}); the model hovers "
         f"{100 * e.hover_time_s / ref['flight_time_s']:.0f} % of it"),
    ]
    width = max(len(k) for k, _ in rows)
    return ([f"{k:<{width}}  {val}" for k, val in rows] + [f"note: {n}" for n in e.notes]
            + [f"warning: {w}" for w in e.warnings])
