"""``drake-energy predict``: the model's energy for the motion of a flown log, beside the
measured energy, per phase and in total."""

from __future__ import annotations

import json

from .common import VEHICLE_HELP

DESCRIPTION = ("The forward-flight model's energy for the motion of a flight log (positions, "
               "velocities: never its battery columns), beside the battery's measured energy "
               "(voltage x current) where the log has it, per phase (take-off, cruise, "
               "landing, hover) and in total, over the airborne window found from the motion. "
               "Formats: the CMU M100 CSV (its payload from the data set's parameters.csv "
               "beside it), a PX4 ULog (.ulg), any CSV through --columns.")


def add_arguments(p) -> None:
    """The ``predict`` command's arguments."""
    p.add_argument("log", help="the flight log (CSV or .ulg)")
    p.add_argument("--vehicle", default="m100", help=VEHICLE_HELP + " (with [forward_flight])")
    p.add_argument("--payload", type=float, default=None, metavar="KG",
                   help="payload [kg] added to the vehicle's mass (default: the data set's, "
                   "else 0)")
    p.add_argument("--format", choices=["m100", "ulog", "columns"], default=None,
                   help="the log's format (default: .ulg is a ULog, else the M100 CSV, or "
                   "columns with --columns)")
    p.add_argument("--columns", default=None, help="generic CSV: QUANTITY=COLUMN[:UNIT],... "
                   "with time, x, y (or lon, lat), z, vx, vy, vz, voltage, current or power")
    p.add_argument("--json", action="store_true", help="print one JSON object instead")


def run(args) -> int:
    import math

    from ..core.errors import InputError
    from ..performance.flightlogs import PHASES, Airframe, predict, read_log
    from ..vehicles.files import get_vehicle
    if args.payload is not None and not (math.isfinite(args.payload) and args.payload >= 0):
        raise InputError(f"--payload must be a number of kg >= 0, got {args.payload:g}")
    frame = Airframe.of(get_vehicle(args.vehicle))
    log = read_log(args.log, args.format, columns=args.columns)
    p = predict(log, frame, args.payload)
    warning = _mismatch_warning(p, args.vehicle)
    if args.json:
        print(json.dumps(dict(p.to_dict(), warnings=[warning] if warning else [])))
        return 0
    print(f"log       {p.name} ({log.fmt}), {p.duration_s:.1f} s airborne, payload "
          f"{p.payload_kg:g} kg, vehicle {args.vehicle}")
    for ph in PHASES:
        q = p.phases[ph]
        if q["duration_s"] <= 0:
            continue
        meas = q["measured_energy_J"]
        print(f"{ph:<9} {q['duration_s']:7.1f} s  model {q['energy_J'] / 1e3:8.2f} kJ"
              + ("" if meas is None else f"  measured {meas / 1e3:8.2f} kJ  "
                 f"({100 * (q['energy_J'] - meas) / meas:+.1f} %)" if meas else ""))
    line = f"total     {p.duration_s:7.1f} s  model {p.energy_J / 1e3:8.2f} kJ"
    if p.measured_energy_J is not None:
        line += (f"  measured {p.measured_energy_J / 1e3:8.2f} kJ  ({p.error_pct:+.1f} %)")
    else:
        line += "  (no battery current in the log)"
    print(line)
    if warning:
        print(f"warning   {warning}")
    for n in p.notes:
        print(f"note      {n}")
    return 0


def _mismatch_warning(p, vehicle: str) -> str | None:
    """One line when the log cannot be of ``vehicle`` (``flightlogs.power_mismatch``)."""
    from ..performance.flightlogs import MISMATCH_FACTOR, power_mismatch
    both = power_mismatch(p)
    if both is None:
        return None
    model, measured = both
    return (f"the log's measured mean power {measured:.4g} W and the model of vehicle "
            f"'{vehicle}' on the same motion, {model:.4g} W, differ by a factor of "
            f"{max(model, measured) / min(model, measured):.3g} (more than "
            f"{MISMATCH_FACTOR:g}, beyond any model error of the right vehicle): this log is "
            f"not of '{vehicle}'; check --vehicle (and --payload, {p.payload_kg:g} kg)")
