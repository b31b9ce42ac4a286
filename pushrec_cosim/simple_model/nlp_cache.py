"""Compiled CasADi solvers cached on disk, keyed by a digest of the NLP's structure.

Building a CasADi ``nlpsol`` derives and sorts the NLP's Jacobians and Hessian (50-100 ms
on this project's machine per solver), which the first plan of a process used to pay.
Deserialising a solver costs as much as building it; loading the NLP's derivatives compiled
to a shared library costs ~2 ms. So:

- :func:`load` returns the solver built on the compiled library ``<digest>.so`` of the
  cache folder when it is there and loads, else ``None``;
- :func:`schedule_compile` (on a miss) writes the C code of the solver's derivatives to
  ``<digest>.c`` and starts the C compiler in the background at the lowest priority
  (``nice -n 19``), so that the *next* process finds the library; the calling process
  builds its solver in memory as before;
- :func:`save_meta` / :func:`load_meta` keep ``<digest>.json``, what a solve needs of the
  structure besides the solver (the parameters' names, the constraints' counts, the
  serialised COM trajectory function), so that a process with the library and the record
  builds no CasADi graph (~20 ms per structure).

The digest covers what the generated code depends on: the caller's structure key, the
source of the module that builds the graph, the solver plugin and options, CasADi's
version and the compiler flags. A missing, partial or corrupt library is ignored (and
removed): the solver is then built in memory, and the result is the same, since the
compiled code performs the operations of CasADi's own virtual machine in the same order
(``tests/simple_model/test_nlp_cache.py`` compares plans).

The cache folder is :func:`pushrec_cosim.config.paths.user_cache_dir` / ``casadi``;
``PUSHREC_CACHE=off`` disables the cache (no reads, no writes, no compiler).
Nothing here is committed to the repository.
"""

from __future__ import annotations

import hashlib
import json
import os
import shlex
import shutil
import subprocess
import time
from pathlib import Path
from typing import Any

#: ``-O1``: the compiled derivatives run faster than CasADi's virtual machine; no
#: ``-ffast-math`` or FMA contraction, so the floating-point operations stay the same.
CFLAGS = ("-O1", "-fPIC", "-shared", "-ffp-contract=off")
#: A ``<digest>.c`` older than this (s) with no library is a compile that died: retry.
_STALE_S = 600.0


def enabled() -> bool:
    """False when ``PUSHREC_CACHE=off`` (:func:`~pushrec_cosim.config.paths.user_cache_enabled`)."""
    from pushrec_cosim.config.paths import user_cache_enabled

    return user_cache_enabled()


def folder() -> Path:
    """The cache folder of the compiled solvers (not created here)."""
    from pushrec_cosim.config.paths import user_cache_dir

    return user_cache_dir() / f"casadi-{_casadi_version()}"


def _casadi_version() -> str:
    import casadi as ca

    return str(getattr(ca, "__version__", "unknown"))


def digest(key: Any, source_files: tuple[Path, ...], plugin: str, opts: dict) -> str:
    """sha256 (hex, 24 characters) of everything the generated code depends on."""
    h = hashlib.sha256()
    h.update(json.dumps([repr(key), plugin, repr(sorted(opts.items())), _casadi_version(),
                         CFLAGS]).encode())
    for f in source_files:
        h.update(f.read_bytes())
    return h.hexdigest()[:24]


def load(name: str, plugin: str, opts: dict, dig: str, n_x: int, n_p: int, n_g: int):
    """The solver on the compiled library of ``dig``, or None (missing, corrupt, other shape).

    A library that does not load or whose NLP has another shape is removed.
    """
    if not enabled():
        return None
    import casadi as ca

    lib = folder() / f"{dig}.so"
    if not lib.is_file():
        return None
    try:
        solver = ca.nlpsol(name, plugin, str(lib), opts)
        shapes = (solver.size1_in("x0"), solver.size1_in("p"), solver.size1_in("lbg"))
        if shapes == (n_x, n_p, n_g):
            return solver
    except RuntimeError:
        pass
    lib.unlink(missing_ok=True)
    return None


def save_meta(dig: str, meta: dict) -> None:
    """Write ``<dig>.json``: what a solve needs of the structure besides its solvers.

    (The parameters' names, the constraints' counts, the serialised trajectory function:
    with it and the library a process builds no CasADi graph.) A no-op when the cache is
    off, the record exists or the folder is not writable.
    """
    if not enabled():
        return
    path = folder() / f"{dig}.json"
    if path.is_file():
        return
    tmp = path.with_name(f"tmp_{dig}_{os.getpid()}.json")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(meta))
        os.replace(tmp, path)
    except OSError:
        tmp.unlink(missing_ok=True)


def load_meta(dig: str) -> dict | None:
    """The record of :func:`save_meta`, or None (missing or unreadable: then removed)."""
    if not enabled():
        return None
    path = folder() / f"{dig}.json"
    try:
        meta = json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        remove_meta(dig)
        return None
    return meta if isinstance(meta, dict) else None


def remove_meta(dig: str) -> None:
    """Remove ``<dig>.json`` (an unusable record)."""
    if enabled():
        (folder() / f"{dig}.json").unlink(missing_ok=True)


def schedule_compile(solver, dig: str, wait: bool = False) -> Path | None:
    """Write ``<dig>.c`` (the solver's derivatives) and compile it to ``<dig>.so``.

    In the background (a detached, niced ``cc``) unless ``wait``; a no-op when the cache
    is off, when no C compiler is found, when the folder is not writable or when another
    process is already compiling this digest. Returns the library's path (which exists
    only once the compiler is done) or None.
    """
    if not enabled():
        return None
    cc = shutil.which(os.environ.get("CC", "cc"))
    if cc is None:
        return None
    d = folder()
    lib, src = d / f"{dig}.so", d / f"{dig}.c"
    try:
        d.mkdir(parents=True, exist_ok=True)
        if lib.is_file():
            return lib
        if src.is_file() and time.time() - src.stat().st_mtime < _STALE_S and not wait:
            return lib  # another process compiles it
        tmp_c = d / f"tmp_{dig}_{os.getpid()}.c"  # a C identifier: CasADi names the code by it
        cwd = os.getcwd()
        os.chdir(d)  # generate_dependencies takes a bare file name
        try:
            solver.generate_dependencies(tmp_c.name)
        finally:
            os.chdir(cwd)
        os.replace(tmp_c, src)
    except (OSError, RuntimeError):
        return None
    tmp_so = d / f"{dig}.{os.getpid()}.tmp.so"
    cmd = " ".join([shlex.quote(cc), *CFLAGS, shlex.quote(str(src)), "-o",
                    shlex.quote(str(tmp_so)), "-lm", "&&", "mv", "-f",
                    shlex.quote(str(tmp_so)), shlex.quote(str(lib)), ";", "rm", "-f",
                    shlex.quote(str(tmp_so))])
    try:
        if wait:
            subprocess.run(["sh", "-c", cmd], check=False, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
        else:
            subprocess.Popen(["nice", "-n", "19", "sh", "-c", cmd], stdin=subprocess.DEVNULL,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
    except OSError:
        return None
    return lib
