"""CasADi functions compiled to C and called through ctypes.

CasADi's own Python call costs about 40-50 us per evaluation (argument conversion), several
times the evaluation itself; the IK calls its functions a few times per frame. Here the functions
are code-generated with dense outputs, compiled once with the system C compiler into a cached
shared library (keyed by the hash of the generated C source), and called with preallocated
numpy buffers. Without a compiler, `compile_functions` returns None and callers use CasADi.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

_INT = ctypes.c_longlong  # casadi_int


def _cache_dir() -> Path:
    root = os.environ.get("HMIMIC_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "hmimic")
    return Path(root) / "casadi"


class CompiledFunction:
    """Call a generated CasADi function: out = f(x, p) with dense outputs as numpy arrays."""

    def __init__(self, lib: ctypes.CDLL, f: ca.Function):
        self._fn = getattr(lib, f.name())
        self._fn.restype = ctypes.c_int
        self._ins = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        self._outs = [np.zeros(f.size_out(i), order="F") for i in range(f.n_out())]
        self._arg = (ctypes.c_void_p * max(f.sz_arg(), 1))()
        self._res = (ctypes.c_void_p * max(f.sz_res(), 1))()
        self._iw = np.zeros(max(f.sz_iw(), 1), dtype=np.int64)
        self._w = np.zeros(max(f.sz_w(), 1))
        for i, a in enumerate(self._ins):
            self._arg[i] = a.ctypes.data
        for i, o in enumerate(self._outs):
            self._res[i] = o.ctypes.data
        self._iw_p = self._iw.ctypes.data_as(ctypes.POINTER(_INT))
        self._w_p = self._w.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    def __call__(self, *args: np.ndarray) -> list[np.ndarray]:
        for buf, a in zip(self._ins, args, strict=True):
            buf[:] = np.ravel(a, order="F")
        if self._fn(self._arg, self._res, self._iw_p, self._w_p, 0) != 0:
            raise RuntimeError("compiled CasADi function failed")
        return [o.copy() for o in self._outs]


def compile_functions(functions: list[ca.Function], name: str) -> list[CompiledFunction] | None:
    """Generate, compile (cached) and load; None when no C compiler is available."""
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if cc is None:
        return None
    dense = []
    for f in functions:
        sx_in = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
        outs = [ca.densify(o) for o in f(*sx_in)] if f.n_out() > 1 else [ca.densify(f(*sx_in))]
        dense.append(ca.Function(f.name(), sx_in, outs, f.name_in(), f.name_out()))
    with tempfile.TemporaryDirectory() as tmp:
        gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        for f in dense:
            gen.add(f)
        src_path = Path(gen.generate(tmp + os.sep))
        source = src_path.read_bytes()
        lib_path = _cache_dir() / f"{name}_{hashlib.sha256(source).hexdigest()[:20]}.so"
        if not lib_path.is_file():
            lib_path.parent.mkdir(parents=True, exist_ok=True)
            tmp_lib = Path(tmp) / "lib.so"
            done = subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", str(tmp_lib),
                                   str(src_path), "-lm"], capture_output=True)
            if done.returncode != 0:
                return None
            os.replace(tmp_lib, lib_path) if _same_fs(tmp_lib, lib_path) else shutil.move(
                str(tmp_lib), lib_path)
    lib = ctypes.CDLL(str(lib_path))
    return [CompiledFunction(lib, f) for f in dense]


def _same_fs(a: Path, b: Path) -> bool:
    try:
        return os.stat(a).st_dev == os.stat(b.parent).st_dev
    except OSError:
        return False
