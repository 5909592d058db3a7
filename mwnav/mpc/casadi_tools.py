"""Helpers that make small CasADi problems fast from Python (used by :class:`mwnav.mpc.MPC`).

- :class:`Buffered`: evaluate a Function in place on numpy arrays. Calling a Function with numpy
  arguments converts each one to a ``DM`` first (about 60 us apiece on the test machine), which is
  more than a warm-started QP of the MPC takes.
- :func:`compile_cached`: generate C code for an NLP solver's functions, compile it once and reuse
  the shared library, found by the hash of its source (CasADi's own ``jit`` recompiles every time,
  a few seconds per build).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

import casadi as ca
import numpy as np

__all__ = ["Buffered", "compile_cached"]


class Buffered:
    """A CasADi Function evaluated in place on numpy arrays, through ``Function.buffer()``.

    ``inputs[i]`` and ``outputs[i]`` hold the nonzeros (column-major) of input/output ``i``.
    Every input and output is bound: the HPIPM interface of CasADi 3.8.2 writes outputs the caller
    did not ask for (a NULL output crashes it) and leaves the buffer's result pointers changed
    after a solve, so its buffer needs ``rebind_outputs=True`` (a few us a call) or every later
    solve returns the first solution.

    Examples
    --------
    >>> import casadi as ca
    >>> x = ca.SX.sym("x", 2)
    >>> double = mwnav.mpc.casadi_tools.Buffered(ca.Function("double", [x], [2 * x]))
    >>> double.inputs[0][:] = [1.0, 2.0]
    >>> double(), double.outputs[0]
    (0, array([2., 4.]))
    """

    def __init__(self, function: ca.Function, *, rebind_outputs: bool = False) -> None:
        self.function = function
        self._rebind = rebind_outputs
        self._buffer, self._eval = function.buffer()
        self.inputs = [np.zeros(function.nnz_in(i)) for i in range(function.n_in())]
        self.outputs = [np.zeros(function.nnz_out(i)) for i in range(function.n_out())]
        # The outputs' memoryviews, made once: rebinding (every call, for HPIPM) reuses them.
        self._views = [(i, memoryview(array)) for i, array in enumerate(self.outputs)]
        for i, array in enumerate(self.inputs):
            self.bind_input(i, array)
        self._bind_outputs()

    def _bind_outputs(self) -> None:
        set_res = self._buffer.set_res
        for i, view in self._views:
            set_res(i, view)

    def bind_input(self, index: int | str, array: np.ndarray) -> None:
        """Read input ``index`` (number or name) from ``array`` (contiguous float64) from now on."""
        if isinstance(index, str):
            index = self.function.index_in(index)
        if array.dtype != np.float64 or not array.flags.c_contiguous:
            raise ValueError("a buffer input must be a contiguous float64 array")
        self.inputs[index] = array
        self._buffer.set_arg(index, memoryview(array))

    def __call__(self) -> int:
        """Evaluate; returns the Function's return code (0 on success)."""
        if self._rebind:
            self._bind_outputs()
        self._eval()
        return int(self._buffer.ret())

    def stats(self) -> dict:
        """The statistics of the last evaluation (solver status, iterations, ...)."""
        return self._buffer.stats()


def compile_cached(
    name: str,
    solver: ca.Function,
    flags: Sequence[str] = ("-O1",),
    cache: str | os.PathLike | None = None,
) -> str:
    """Compile ``solver``'s functions to a shared library once; return the library's path.

    Pass the path to ``casadi.nlpsol(name, plugin, path, options)``. The library is cached under
    ``cache`` (default ``$XDG_CACHE_HOME/mwnav/jit`` or ``~/.cache/mwnav/jit``) by the hash of the
    generated C code and the flags, and written atomically, so processes can share the cache.

    Raises
    ------
    RuntimeError
        No C compiler (``gcc`` or ``cc``) on PATH.
    """
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        raise RuntimeError(
            "solver_options['jit'] needs a C compiler (gcc or cc) on PATH; install one or drop jit"
        )
    if cache is None:
        cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "mwnav" / "jit"
    cache = Path(cache)
    cache.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
        # CasADi writes generated code into the working directory, under a plain C name.
        solver.generate_dependencies(f"{name}.c")
        source = Path(tmp, f"{name}.c").read_bytes()
        digest = hashlib.sha1(source + " ".join(flags).encode()).hexdigest()[:16]
        library = cache / f"{name}_{digest}.so"
        if not library.exists():
            subprocess.run(
                [compiler, "-fPIC", "-shared", *flags, f"{name}.c", "-o", "partial.so"],
                check=True,
                capture_output=True,
            )
            staged = shutil.copy("partial.so", cache / f".{library.name}.{os.getpid()}")
            os.replace(staged, library)
    return str(library)
