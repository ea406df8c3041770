"""``drake-energy identify --format m100|ulog|columns``: the forward-flight model fitted to
flight logs (the thrust-stand formats stay in :mod:`drake_energy.cli.identify`)."""

from __future__ import annotations

import re
from pathlib import Path

FLIGHT_FORMATS = ("m100", "ulog", "columns")


def vehicle_text(base_path, ff, lines: list, name: str) -> str:
    """The base vehicle file's text with its ``power_model`` and ``[forward_flight]``
    replaced by the fitted ones (and its name by ``name``)."""
    from ..vehicles.files import forward_flight_toml
    text = Path(base_path).read_text(encoding="utf-8")
    text = re.sub(r"(?ms)^\[forward_flight\].*?(?=^\[|\Z)", "", text)
    text = re.sub(r"(?m)^power_model\s*=.*\n", "", text)
    text = re.sub(r'(?m)^name\s*=.*$', f'name = "{name}"\npower_model = "forward-flight"',
                  text, count=1)
    head = "".join(f"# {line}\n" for line in lines)
    return head + text.rstrip("\n") + "\n\n" + "\n".join(forward_flight_toml(ff)) + "\n"


def _warnings(ident, base) -> list:
    """One ``warning`` line each: the fitted parameters the logs leave undetermined, and
    logs that cannot be of ``base`` (its model before the fit against their measured power,
    as ``predict`` judges a log), with what the file keeps from ``base`` regardless."""
    from ..performance.flightlogs import (MISMATCH_FACTOR, Airframe, base_mismatch, plural,
                                          undetermined)
    out = []
    loose = undetermined(ident.fit)
    if loose:
        out.append("warning  not determined by these logs: " + "; ".join(
            f"{n} {why}" for n, why in loose) + ": the file holds them as fitted (more "
            "flights, or flights of other speeds and payloads, would fix them)")
    far = base_mismatch(ident.logs, Airframe.of(base), ident.payloads)
    if far:
        name, what, model, measured = max(far, key=lambda f: max(f[2] / f[3], f[3] / f[2]))
        said = (f"its model's mean power on the motion of log {name} is {model:.4g} W, the "
                f"measured {measured:.4g} W" if what == "mean" else
                f"its hover power {model:.4g} W against log {name}'s {measured:.4g} W in "
                "hover")
        logs = sorted({f[0] for f in far})
        pack = base.battery
        kept = [f"mass {base.m:g} kg"] + ([
            f"battery ({plural(pack.cells, 'cell')}, {pack.voltage:g} V, "
            f"{pack.C / 3.6:.4g} mAh)"] if pack else [])
        out.append(f"warning  {len(logs)} of {plural(len(ident.logs), 'log')} cannot be of "
                   f"--base '{base.name}' (beyond a factor of {MISMATCH_FACTOR:g}): {said}; "
                   "the file keeps the base's " + ", ".join(kept) + ", which the logs do not "
                   "replace: check --base (and --mass, --payload)")
    return out


def run(args) -> int:
    import dataclasses
    import math

    from ..core.errors import InputError
    from ..performance.flightlogs import (CITATION, Airframe, best_speeds, identification_lines,
                                          identify_flights, plural)
    from ..vehicles.files import PRESETS, get_vehicle, load_vehicle, preset_path
    from .common import _writable, save_figure
    if not args.base:
        raise InputError("identify from flight logs needs --base VEHICLE (a preset or a "
                         ".toml with [forward_flight]): the airframe, the rotor radius and "
                         "the starting values come from it")
    base = get_vehicle(args.base)
    if args.mass is not None:
        base = base.with_mass(args.mass)
    if args.payload is not None and not (math.isfinite(args.payload) and args.payload >= 0):
        raise InputError(f"--payload must be a number of kg >= 0, got {args.payload:g}")
    out = _writable(args.out, "--out")
    figure = _writable(args.figure, "--figure")
    frame = Airframe.of(base)
    ident = identify_flights(args.data, frame, fmt=args.format, columns=args.columns,
                             payload_kg=args.payload, folds=args.folds)
    lines = identification_lines(ident) + _warnings(ident, base)
    for line in lines:
        print(line)
    ff = ident.fit.frame.ff
    fitted = dataclasses.replace(base, forward_flight=ff, power_model="forward-flight",
                                 energy=dataclasses.replace(
                                     base.energy, avionics_power=ident.fit.frame.avionics_power))
    b = best_speeds(fitted)
    print(f"speeds   level flight, still air: hover {b['hover_W']:.1f} W, best endurance "
          f"{b['endurance_speed']:.2f} m/s ({b['endurance_W']:.1f} W), best range "
          f"{b['range_speed']:.2f} m/s ({b['range_W']:.1f} W)")
    base_path = preset_path(args.base) if args.base in PRESETS else args.base
    note = [f"identified by drake-energy identify --format {args.format} from "
            f"{plural(len(ident.logs), 'flight log')}"] + lines
    if args.format == "m100":
        note.append(f"data: {CITATION}")
    note.append("the [airframe] avionics_power of this file is the base's; the fitted one "
                f"is {ident.fit.frame.avionics_power:.4g} W")
    text = vehicle_text(base_path, dataclasses.replace(
        ff, source=f"fitted to {plural(len(ident.logs), 'flight log')} by drake-energy "
        "identify"),
        note, args.name or out.stem)
    try:
        Path(out).write_text(text, encoding="utf-8")
    except OSError as e:
        raise InputError(f"cannot write --out {out}: {e.strerror}") from None
    load_vehicle(out)  # what --vehicle FILE will read
    print(f"wrote    {out}")
    if figure is not None:
        import matplotlib
        matplotlib.use("Agg")  # a file, never a window
        from ..outputs.plots import flight_log_figure
        save_figure(flight_log_figure(ident), figure)
    return 0
