"""``drake-energy studio``: plan by hand in the browser (:mod:`drake_energy.apps.studio`)."""

from __future__ import annotations

from .common import VEHICLE_HELP, _writable

DESCRIPTION = ("Open a MeshCat page that re-solves the flight as you move its sliders (goal, "
               "yaw, end time or free end time, wind, payload, the selected obstacle) and "
               "press its buttons (solve, add/remove obstacle, switch vehicle, fly it in "
               "closed loop, save, undo).  Each change is solved warm from the flight shown "
               "and drawn at once, purple until its verification passes, then orange; a "
               "newer change stops the work under way.  Runs until Ctrl-C.")


def add_arguments(p) -> None:
    """The ``studio`` command's arguments."""
    p.add_argument("flight", nargs="?", metavar="FLIGHT.json",
                   help="start from this result (solve --out): its problem and its flight "
                        "(default: morbidi2016 scenario 1, or the scene's example flight)")
    p.add_argument("--vehicle", help=VEHICLE_HELP + " (default: phantom2, or the flight's)")
    p.add_argument("--scene", help="a world: a shipped scene (poles, courtyard) or a scene "
                                   "file (.toml, .sdf)")
    p.add_argument("--knots", type=int, default=31,
                   help="knots of the first slider solve (the next ones keep the shown "
                        "flight's mesh; the solve button refines the mesh)")
    p.add_argument("--port", type=int, help="the page's local port (default: a free one)")
    p.add_argument("--save-dir", default=".", metavar="DIR",
                   help="where the save button writes studio-N.json")


def check(args) -> None:
    """The numbers, --save-dir, and the files read (the flight, the vehicle, the scene),
    before the studio's modules load pydrake and MeshCat (a refusal took 3-4 s at load 9)."""
    from ..core.errors import InputError
    if not 5 <= args.knots <= 201:
        raise InputError(f"--knots must be from 5 to 201 for the studio, got {args.knots}")
    if args.port is not None and not 1 <= args.port <= 65535:
        raise InputError(f"--port must be a port number 1-65535, got {args.port}")
    _writable(args.save_dir, "--save-dir", directory=True)
    if args.flight:
        from ..outputs.results import Result
        Result.load(args.flight)
    if args.vehicle:
        from ..vehicles.files import get_vehicle
        get_vehicle(args.vehicle)
    if args.scene:
        from ..problems.scene_files import load_scene, scene_path
        if scene_path(args.scene).suffix.lower() not in (".sdf", ".urdf", ".xml"):
            load_scene(args.scene)  # (a model file is read by Drake's parser, in run)


def run(args) -> int:
    import time

    from ..apps.studio import Studio, problem_of_result, scene_problem
    result = None
    if args.flight:
        from ..outputs.results import Result
        result = Result.load(args.flight)
        problem = problem_of_result(result, args.vehicle)
        if args.vehicle:
            result = None  # another vehicle: solve again
        if args.scene:
            import dataclasses

            from ..problems.scene_files import load_scene
            problem = dataclasses.replace(problem, world=load_scene(args.scene))
            result = None  # another world: solve again
    elif args.scene:
        problem = scene_problem(args.scene, args.vehicle or "phantom2")
    else:
        import dataclasses

        from ..apps.scenarios import scenario1
        from ..vehicles.files import get_vehicle
        problem = scenario1()
        if args.vehicle:
            problem = dataclasses.replace(problem, vehicle=get_vehicle(args.vehicle))
    from ..core.progress import enable
    enable(every=float("inf"))  # a server: no heartbeat lines (the page shows what runs)
    studio = Studio(problem, result=result, knots=args.knots, save_dir=args.save_dir,
                    port=args.port)
    url = studio.show()
    print(f"studio: {url}  (open it; Ctrl-C to quit)", flush=True)
    from .signals import pressed
    try:
        while not pressed():  # also a press that C code swallowed (see signals.pressed)
            time.sleep(0.5)
    finally:
        studio.close()
