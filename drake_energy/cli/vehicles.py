"""``drake-energy vehicles``: the presets, or one vehicle file, with their derived figures."""

from __future__ import annotations

from ..core.errors import InputError

DESCRIPTION = ("`drake-energy vehicles` lists the presets with their derived figures; "
               "`drake-energy vehicles show FILE_OR_NAME` prints one vehicle's. A preset's "
               "file (printed as its path) is the documented example of the format: copy it, "
               "edit it, pass it with --vehicle FILE.")


def add_arguments(p) -> None:
    """The ``vehicles`` command's arguments."""
    p.add_argument("action", nargs="?", choices=["list", "show"], default="list",
                   help="list the presets, or show one vehicle")
    p.add_argument("vehicle", nargs="?", help="with show: a preset name or a .toml file")


def run(args) -> int:
    from ..vehicles.files import PRESETS, describe_vehicle, get_vehicle, preset_path
    if args.action == "show":
        if not args.vehicle:
            raise InputError("vehicles show needs a preset name or a vehicle .toml file")
        names = [args.vehicle]
    else:
        if args.vehicle:
            raise InputError(f"vehicles list takes no argument, got '{args.vehicle}' "
                             "(did you mean `vehicles show`?)")
        names = list(PRESETS)
    for i, name in enumerate(names):
        vehicle = get_vehicle(name)
        rows = describe_vehicle(vehicle) + _pack_rows(vehicle)
        where = preset_path(name) if name in PRESETS else name
        print(("\n" if i else "") + f"{rows[0][1]}  ({where})")
        width = max(len(k) for k, _ in rows)
        for k, val in rows[1:]:
            print(f"  {k:<{width}}  {val}")
    return 0


def _pack_rows(vehicle) -> list:
    """A row flagging a pack its motors cannot hover on (``endurance.check_pack_hovers``:
    the refusal of endurance, solve --max-range and solve --reserve), else none."""
    from ..performance.endurance import check_pack_hovers
    if getattr(vehicle, "battery", None) is None or getattr(vehicle, "motor", None) is None:
        return []
    try:
        check_pack_hovers(vehicle)
    except InputError as e:
        why = str(e).split("cannot hover on its pack: ", 1)[-1]
        return [("flag", f"its pack cannot hover it ({why}): endurance, solve --max-range and "
                         "solve --reserve refuse it")]
    return []
