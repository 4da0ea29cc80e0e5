"""CasADi functions compiled to C once per model structure and cached on disk.

:func:`compile_functions` generates the C code of a set of SX functions (``Function.generate`` via
:class:`casadi.CodeGenerator`), names the shared library after the SHA-256 of that source (or of a
caller's ``key`` that determines it, e.g. the serialised node function, so that a cache hit
generates no C), the CasADi version and the compiler command, builds it only when it is not in the cache directory (``$PERIODIC_OCP_CACHE``,
default ``~/.cache/periodic_ocp``) and loads the functions with :func:`casadi.external`.  Without a
working compiler, or when compiling or loading fails, it returns ``None`` and the caller keeps the
SX virtual machine; :class:`CompileInfo` says which happened, how long it took and whether the cache
was hit.  ``$CC`` chooses the compiler (default ``gcc``, else ``cc``).

Optimisation level, measured on the 10-mode Ch. 8 blade (node, Jacobian and Hessian blocks: 9.3 MB
of C; gcc 12, 2 shared cores): -O0 compiles in 15 s and makes the OCP (12 elements) 1.5× faster
than the SX virtual machine; -O1 compiles in 60 s (190 s with the cores loaded) and is 2.3× faster;
-O2 did not finish in 15 min (1.2 GB of compiler memory).  Default: -O1, paid once per model.
"""
from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, asdict
from pathlib import Path

import casadi as ca

__all__ = ["CompileInfo", "cache_dir", "compiler", "compiler_available", "compile_functions", "history"]

_HISTORY: list = []


def history() -> list:
    """The :class:`CompileInfo` of every :func:`compile_functions` call of this process."""
    return list(_HISTORY)


@dataclass
class CompileInfo:
    """What :func:`compile_functions` did."""

    compiled: bool             #: the returned functions run compiled C
    cache_hit: bool            #: the library was already in the cache
    compile_time_s: float      #: time spent in the compiler (0 on a cache hit)
    generate_time_s: float     #: time to generate the C source
    flags: str
    library: str | None = None
    source_bytes: int = 0
    reason: str = ""           #: why the virtual machine is used, if it is
    pending: bool = False      #: a background compilation of ``library`` was started

    def to_dict(self) -> dict:
        return asdict(self)


def cache_dir() -> Path:
    """``$PERIODIC_OCP_CACHE`` or ``~/.cache/periodic_ocp``."""
    return Path(os.environ.get("PERIODIC_OCP_CACHE") or Path.home() / ".cache" / "periodic_ocp")


def compiler() -> str | None:
    """Path of the C compiler (``$CC``, else gcc, else cc), or None."""
    for name in ([os.environ["CC"]] if os.environ.get("CC") else []) + ["gcc", "cc"]:
        path = shutil.which(name)
        if path:
            return path
    return None


def compiler_available() -> bool:
    return compiler() is not None


def _start_background(cmd: list, src: bytes, lib: Path, info: CompileInfo) -> None:
    """Compile in a detached process (it outlives this one); lock files keep one at a time."""
    lock = lib.with_suffix(".lock")
    try:
        for other in lib.parent.glob("*.lock"):
            if time.time() - other.stat().st_mtime > 3600:
                other.unlink()  # stale: its compiler was killed
        if any(lib.parent.glob("*.lock")):
            # one background compiler at a time (a sweep over models would start one per model)
            info.reason = "another background compilation is running"
            return
        fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        info.reason = "being compiled in the background by another process"
        return
    except OSError as e:
        info.reason = f"cannot write the cache: {e}"
        return
    os.close(fd)
    c_file = lib.with_suffix(".c")
    c_file.write_bytes(src)
    part = lib.with_suffix(".part")
    script = (" ".join(map(shlex.quote, cmd + [str(c_file), "-o", str(part), "-lm"]))
              + f" && mv {shlex.quote(str(part))} {shlex.quote(str(lib))}; "
              + f"rm -f {shlex.quote(str(c_file))} {shlex.quote(str(lock))} {shlex.quote(str(part))}")
    subprocess.Popen(["/bin/sh", "-c", script], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL, start_new_session=True)
    info.reason = "compiling in the background"
    info.pending = True


def compile_functions(functions: list, flags: str = "-O1", name: str = "periodic_ocp_nodes",
                      background: bool = False, key: bytes | None = None) -> tuple[dict | None, CompileInfo]:
    """Compile ``functions`` (CasADi Functions, distinct names) into one cached shared library.

    Returns ``({name: external Function}, info)``, or ``(None, info)`` when the virtual machine has to
    be used (``info.reason``).  ``background``: on a cache miss, start the compiler in a detached
    process and return at once (``info.pending``; the library appears at ``info.library``).
    ``key``: bytes that determine the generated source (e.g. the serialised function the others are
    derived from), hashed instead of the source so that a cache hit generates no C code.
    """
    fns, info = _compile(functions, flags, name, background, key)
    _HISTORY.append(info)
    return fns, info


def _generate(functions, name, tmp) -> bytes:
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    for f in functions:
        cg.add(f)
    cg.generate(tmp + os.sep)
    return Path(tmp, f"{name}.c").read_bytes()


def _compile(functions, flags, name, background, key):
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="periodic_ocp_cg_") as tmp:
        src = _generate(functions, name, tmp) if key is None else None
        cc = compiler()
        info = CompileInfo(False, False, 0.0, time.perf_counter() - t0, flags, None, len(src or b""))
        if cc is None:
            info.reason = "no C compiler found"
            return None, info
        cmd = [cc, "-shared", "-fPIC", *flags.split()]
        ident = (src if key is None else key + ca.__version__.encode() + ",".join(f.name() for f in functions).encode())
        digest = hashlib.sha256(ident + " ".join(cmd[1:]).encode() + Path(cc).name.encode()).hexdigest()[:24]
        lib = cache_dir() / f"{name}_{digest}.so"
        info.library = str(lib)
        if not lib.exists() and src is None:
            t1 = time.perf_counter()
            src = _generate(functions, name, tmp)
            info.generate_time_s, info.source_bytes = time.perf_counter() - t1, len(src)
        if lib.exists():
            info.cache_hit = True
        elif background:
            lib.parent.mkdir(parents=True, exist_ok=True)
            _start_background(cmd, src, lib, info)
            return None, info
        else:
            try:
                lib.parent.mkdir(parents=True, exist_ok=True)
                part = lib.with_suffix(f".{os.getpid()}.part")
                t1 = time.perf_counter()
                subprocess.run(cmd + [str(Path(tmp, f"{name}.c")), "-o", str(part), "-lm"], check=True,
                               capture_output=True, text=True)
                info.compile_time_s = time.perf_counter() - t1
                os.replace(part, lib)  # atomic: a concurrent process sees the whole library or none
            except (OSError, subprocess.CalledProcessError) as e:
                detail = getattr(e, "stderr", "") or str(e)
                info.reason = f"compilation failed: {detail.strip().splitlines()[-1] if detail.strip() else e}"
                return None, info
    try:
        out = {f.name(): ca.external(f.name(), str(lib)) for f in functions}
    except RuntimeError as e:
        info.reason = f"loading {lib} failed: {str(e).splitlines()[0]}"
        return None, info
    info.compiled = True
    return out, info
