"""``drake-energy``: thin command line over the package.

Exit codes: 0 verified success, 1 solver failure or failed verification, 2 bad input.

One module per command (``solve``, ``sweep``, ``replay``, ``reproduce``, ``baseline``,
``plot``, ``vehicles``, ``export``, ``track``), each with ``add_arguments(parser)`` and
``run(args) -> int``; ``app.COMMANDS`` registers them (a new command is a module and an
entry there).  Shared: ``common`` (help formatter, progress, output checks, flag groups),
``report`` (the summary text), ``problem`` (``solve``'s arguments as a problem).
"""

from __future__ import annotations

from .app import COMMANDS, INTERRUPTED, Command, _parser, main, version
from .common import DEFAULT_GOAL, VEHICLE_HELP, _finish, _Help, _Progress, _writable
from .problem import PLANAR_DEFAULT, build_problem
from .report import mesh_table, summary

# the names the tests, notebooks and scripts import from drake_energy.cli (cli.py's)
__all__ = ["COMMANDS", "DEFAULT_GOAL", "INTERRUPTED", "PLANAR_DEFAULT", "VEHICLE_HELP",
           "Command", "_Help", "_Progress", "_finish", "_parser", "_writable", "build_problem",
           "main", "mesh_table", "summary", "version"]
