"""A group's block functions compiled to C, once per machine: CasADi's code generator
writes the functions (value, Jacobian, Hessian of one binding), the C compiler (``$CC``,
else ``cc``, ``-O1``) makes a shared library named by the first 24 hex digits of the
SHA-256 of the source, kept in the folder ``compiled/`` of the cache directory
(``$DRAKE_ENERGY_CACHE``, else ``$XDG_CACHE_HOME/drake_energy``, else
``~/.cache/drake_energy``), and ``casadi.external`` loads it.  The same
functions, evaluated as machine code instead of CasADi's virtual machine: the same
arithmetic in the same order (no fused multiply-add at ``-O1`` on x86-64).

Where no compiler works (none installed, a read-only cache), :func:`load` returns the
functions it was given and says why in :func:`last_fallback`: compiling is a speed-up,
never a requirement.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import threading
from pathlib import Path

FLAGS = ("-O1", "-shared", "-fPIC")
_LOCK = threading.Lock()
_LOADED: dict = {}  # library path -> {function name: casadi.Function}
_FALLBACK: list = [None]


def cache_dir() -> Path:
    """Where the compiled libraries are kept (see the module docstring)."""
    root = os.environ.get("DRAKE_ENERGY_CACHE")
    if not root:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                                ".cache")
        root = os.path.join(base, "drake_energy")
    return Path(root) / "compiled"


def last_fallback() -> str | None:
    """Why the last :func:`load` evaluated in CasADi's virtual machine (None: compiled)."""
    return _FALLBACK[0]


def load(functions: list, differentiable: tuple = ()) -> list:
    """``functions`` (CasADi SX functions, distinct names) as compiled externals, in order;
    those at the indices ``differentiable`` with their Jacobian compiled beside them
    (``jac_<name>``, which ``casadi.external`` finds: CasADi can differentiate them once);
    on any failure to compile, ``functions`` themselves (:func:`last_fallback` says why)."""
    import casadi as ca
    gen = ca.CodeGenerator("blocks.c", {"with_header": False})
    for f in functions:
        gen.add(f)
    for i in differentiable:
        gen.add(functions[i].jacobian())
    source = gen.dump()
    digest = hashlib.sha256((ca.__version__ + " ".join(FLAGS) + source).encode()).hexdigest()
    path = cache_dir() / f"blocks_{digest[:24]}.so"
    try:
        with _LOCK:
            if str(path) not in _LOADED:
                if not path.exists():
                    from ..core.progress import stage
                    with stage(f"compiling the solver's blocks to C (once per machine: "
                               f"{len(source) / 1e6:.1f} MB of C, into {path.parent})"):
                        _compile(source, path)
                _LOADED[str(path)] = {f.name(): ca.external(f.name(), str(path))
                                      for f in functions}
            loaded = _LOADED[str(path)]
    except (OSError, RuntimeError, subprocess.SubprocessError) as e:
        _FALLBACK[0] = f"not compiled ({type(e).__name__}: {str(e).splitlines()[0][:120]})"
        return list(functions)
    _FALLBACK[0] = None
    return [loaded[f.name()] for f in functions]


def _compile(source: str, path: Path) -> None:
    """Compile ``source`` to the library ``path``, written under a temporary name and moved
    into place (processes compiling the same source at once each write their own)."""
    cc = os.environ.get("CC") or "cc"
    if shutil.which(cc) is None:
        raise OSError(f"no C compiler {cc!r}" + ("" if os.path.dirname(cc) else " on PATH"))
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=path.parent) as tmp:
        c_file, lib = Path(tmp) / "blocks.c", Path(tmp) / path.name
        c_file.write_text(source)
        done = subprocess.run([cc, *FLAGS, str(c_file), "-o", str(lib)],
                              capture_output=True, text=True, timeout=600)
        if done.returncode != 0:
            said = done.stderr.strip()[:200] or "nothing on stderr"
            raise RuntimeError(f"{cc} failed with exit status {done.returncode}: {said}")
        os.replace(lib, path)
