"""Compiled integrands: NGSolve's C++ code generation, with the compiled objects kept on disk.

``CoefficientFunction.Compile(realcompile=True)`` writes the integrand as C++, compiles it with the
``ngscxx`` script NGSolve ships beside the Python executable and links it in. Measured on the paper's
tank (7.2k dofs, one thread): residual evaluations of the fluid 16 -> 4.7 ms, of the solid 5.4 -> 1.8 ms,
Jacobian assembly of the fluid 78 -> 42 ms; but the three forms took 78 s to compile.
Here a small wrapper stands in for ``ngscxx`` on the PATH: it keys each translation unit by the hash
of its source, the compiler command and the real script, and copies a cached object file instead of
compiling. The generated code is free of addresses (NGSolve puts the pointers to parameters and fields
into a separate unit, which is tiny, compiled each time and not kept), and material constants enter as
literals, so scenes that differ only in light, geometry or mesh share the cache, and a sweep compiles
once. NGSolve does not reuse compiled code within a process: the same integrand compiled again (the
forms of a remeshed model, the next case a sweep's worker runs) is generated again, identical but for
the numbers of its pointers (``compiled_code_pointerN``, from a counter of the process). So the key
is the code with those numbers counted from the unit's first, the cached object keeps such relative
names, and ``objcopy --redefine-syms`` renames a copy to the unit's own (without objcopy, the key is
the code as it is: a remesh then compiles anew). Measured on the 15 mm curl of the hard cases (two
remeshes): every remesh compiled its 9-10 units again, ~10 s each on one core, before this.

``solver.compile`` in the scene: ``"auto"`` compiles when a C++ compiler and ``ngscxx`` are found (else
the forms run in NGSolve's interpreted-but-fused ``Compile()`` and a line in the log says so), ``"real"``
requires the compiler, ``"plain"`` never compiles. The environment variable ``NGSLCE_COMPILE``
(``plain`` or ``real``) decides for scenes that say ``"auto"`` (the test suite sets ``plain``: its many
small scenes would each compile their own constants). The cache lives in ``$NGSLCE_COMPILE_CACHE``
(default ``~/.cache/ngslce/compiled``).
"""

from __future__ import annotations

import functools
import logging
import os
import shutil
import sys
from pathlib import Path

log = logging.getLogger(__name__)

CACHE_ENV = "NGSLCE_COMPILE_CACHE"
MODE_ENV = "NGSLCE_COMPILE"
MODES = ("auto", "real", "plain")

_WRAPPER = '''#!{python}
"""ngscxx with an object-file cache (written by ngslce.compiled; safe to delete)."""
import hashlib, os, re, subprocess, sys
REAL = {real!r}
CACHE = {cache!r}
OBJCOPY = {objcopy!r}
POINTER = re.compile(rb"compiled_code_pointer([0-9]+)")
args = sys.argv[1:]
source = args[args.index("-c") + 1] if "-c" in args and "-o" in args else None
if source is not None:
    with open(source, "rb") as f:
        text = f.read()
    if re.search(rb"0x[0-9a-fA-F]{{8,}}", text):  # NGSolve's unit of addresses: new in every process
        source = None


def renamed(src, dst, pairs):
    """Copy the object file src to dst with its symbols renamed (old, new); False if objcopy failed."""
    if not pairs:
        with open(src, "rb") as a, open(dst, "wb") as b:
            b.write(a.read())
        return True
    table = dst + ".symbols"
    with open(table, "wb") as f:
        f.write(b"".join(old + b" " + new + b"\\n" for old, new in pairs))
    ok = subprocess.call([OBJCOPY, "--redefine-syms=" + table, src, dst]) == 0
    os.remove(table)
    return ok


if source is not None:
    target = args[args.index("-o") + 1]
    # The unit's pointers to parameters and fields are numbered by a counter of the process: the
    # same integrand compiled again (after a remesh, in the next case of a sweep's worker) differs
    # only in those numbers. With objcopy, the key is the code numbered from the unit's first pointer,
    # the cached object has those relative names, and a copy is renamed to the unit's own.
    numbers = sorted({{int(n) for n in POINTER.findall(text)}}) if OBJCOPY else []
    base = numbers[0] if numbers else 0
    keyed = POINTER.sub(lambda m: b"ngslce_pointer%d" % (int(m.group(1)) - base), text) if numbers else text
    to_unit = [(b"ngslce_pointer%d" % (n - base), b"compiled_code_pointer%d" % n) for n in numbers]
    key = hashlib.sha256()
    with open(REAL, "rb") as f:
        key.update(f.read())
    key.update(" ".join(a for a in args if a not in (source, target)).encode())
    key.update(keyed)
    cached = os.path.join(CACHE, key.hexdigest() + ".o")
    if os.path.exists(cached) and renamed(cached, target, to_unit):
        sys.exit(0)
    code = subprocess.call([REAL] + args)
    if code == 0:
        partial = cached + ".%d" % os.getpid()
        if renamed(target, partial, [(new, old) for old, new in to_unit]):
            os.replace(partial, cached)
    sys.exit(code)
os.execv(REAL, [REAL] + args)
'''


def cache_directory() -> Path:
    """Where compiled objects are kept (``$NGSLCE_COMPILE_CACHE`` or ``~/.cache/ngslce/compiled``)."""
    return Path(os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "ngslce" / "compiled")


@functools.lru_cache(maxsize=None)
def compiler_setup() -> str | None:
    """Put the caching ``ngscxx`` first on PATH; returns why compiling is impossible, or None.

    ``ngscxx`` calls ``python3`` (to ask ngsolve for its include flags) and ``c++``: the directory of
    the running interpreter goes on the PATH too, so that a venv that is not activated still works.
    """
    bindir = Path(sys.executable).parent
    real = bindir / "ngscxx"
    if not real.exists():
        found = shutil.which("ngscxx")
        if found is None:
            return "NGSolve's ngscxx script is not installed beside the Python executable nor on the PATH"
        real = Path(found)
    if shutil.which("c++") is None and shutil.which("g++") is None:
        return "no C++ compiler (c++ or g++) on the PATH"
    cache = cache_directory()
    wrapper_dir = cache / "bin"
    try:
        wrapper_dir.mkdir(parents=True, exist_ok=True)
        wrapper = wrapper_dir / "ngscxx"
        text = _WRAPPER.format(python=sys.executable, real=str(real), cache=str(cache),
                               objcopy=shutil.which("objcopy"))
        if not wrapper.exists() or wrapper.read_text() != text:
            partial = wrapper.with_suffix(f".{os.getpid()}")
            partial.write_text(text)
            partial.chmod(0o755)
            os.replace(partial, wrapper)
    except OSError as err:  # an unwritable cache: compile without it
        log.warning("compiled-code cache %s is not writable (%s); compiling without a cache", cache, err)
        wrapper_dir = None
    path = [str(p) for p in (wrapper_dir, bindir) if p is not None]
    os.environ["PATH"] = os.pathsep.join(path + [os.environ.get("PATH", "")])
    return None


def resolve_compile(mode: str) -> bool:
    """Whether integrands are compiled to C++ for a scene's ``solver.compile``."""
    if mode not in MODES:
        raise ValueError(f"solver.compile = {mode!r}; must be one of {', '.join(MODES)}")
    if mode == "auto" and os.environ.get(MODE_ENV):
        mode = os.environ[MODE_ENV]
        if mode not in ("plain", "real"):
            raise ValueError(f"environment variable {MODE_ENV} = {mode!r}; must be 'plain' or 'real'")
    if mode == "plain":
        return False
    reason = compiler_setup()
    if reason is None:
        return True
    if mode == "real":
        raise RuntimeError(f"solver.compile = 'real': {reason}; use 'auto' or 'plain'")
    log.info("integrands are not compiled to C++ (%s): forms run as NGSolve's fused Compile()", reason)
    return False


def compile_integrand(integrand, real: bool):
    """``integrand.Compile()``, to C++ when ``real`` (waiting for the compiler)."""
    if not real:
        return integrand.Compile()
    return integrand.Compile(realcompile=True, wait=True)
