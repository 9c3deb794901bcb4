"""Compiled kernels: the optional fast path of the evaluation core.

With the ``fast`` extra (``pip install 'eostool[fast]'``, which brings numba) the hot look-ups of each
family also exist as compiled loops over the points, one pass over memory per quantity, that let go
of the GIL (so the threads of :mod:`eostool.eos.parallel` run them on every core). They give the same
numbers as the numpy path, each kernel tested bit for bit against it; the float32 kernels that call
the C library's ``expf`` or ``powf``, as SWIFT's C does, differ from numpy's rounded float64 ``exp``
in a last bit at a few points in 1e5, and there give SWIFT's value.

Importing numba and loading the kernels costs about half a second, once per process, so by default
(``EOSTOOL_KERNELS=auto``) they are used only where that pays: once a family has been asked for
:data:`COMPILED_MIN` points in this process (:data:`FIRST_LOAD_MIN` for some families), in one call
or over many (the chunks of a snapshot), and then for every array of at least :data:`LOADED_MIN`
points. A one-off look-up of a million points stays on numpy, which takes tens of milliseconds.
``EOSTOOL_KERNELS=numpy`` never uses them; ``EOSTOOL_KERNELS=compiled`` uses them for every array
(an error when numba is not installed). The kernels live in
``eostool/eos/kernels/``, one module per family, and are imported only through :func:`kernels`.

numba compiles each kernel once (a few seconds) and keeps the machine code on disk: in
``__pycache__`` beside the kernel's source when that directory is writable, else (a read-only
install) in ``~/.cache/numba`` (``$XDG_CACHE_HOME/numba``), or where ``NUMBA_CACHE_DIR`` says.
``PYTHONDONTWRITEBYTECODE`` does not stop it. The cache is stamped with all of
``eostool/eos/kernels/``'s sources (:mod:`eostool.eos.kernels`), not each kernel's own file only, so
an edit to any of them compiles the kernels afresh.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import os
import threading
from collections.abc import Callable
from types import ModuleType
from typing import Any

import numpy as np

from eostool.errors import UnsupportedError

#: The environment variable that chooses the kernels: ``auto`` (default), ``numpy`` or ``compiled``.
KERNELS_ENV = "EOSTOOL_KERNELS"
#: In ``auto`` mode, a family's kernels are loaded once this many of its points have been asked for
#: (in one call or several): about where the time they save pays for the half second of loading them
#: (Tillotson and table look-ups save 10-150 ns per point).
COMPILED_MIN = 1 << 23
#: Once a family's kernels are loaded, arrays of at least this many points use them.
LOADED_MIN = 1 << 12
#: Families whose first load needs other array sizes than :data:`COMPILED_MIN` to pay for it: the
#: ideal gas saves 2-6 ns per point (numpy is already near the memory bandwidth), so the half second
#: of loading numba pays only from about 1e8 points (2^26 is 6.7e7). The inverse look-ups of SESAME-
#: style tables (the state from (rho, P), (P, u), (P, T), (P, s)) need fewer: on 2 cores their kernels
#: save 0.25-0.5 us per point of (rho, P), (P, u), (P, T) (numpy's 0.5-0.8 us against 0.23-0.25) and
#: 1.3-2.1 us of (P, s) (1.7-2.5 us against 0.4), so the 0.45 s of loading numba and them pays from
#: 2.1e5 (P, s) to 1.8e6 points ((rho, P) at 0.25 us); 2^20 (1.05e6) lies between. (Their first
#: compilation on a new install takes about a minute per precision, which no threshold pays for;
#: numba then keeps them on disk.)
FIRST_LOAD_MIN: dict[str, int] = {"ideal_gas": 1 << 26, "sesame_inverse": 1 << 20}
#: Families that load another's kernels with theirs (their kernels call its): that family is then
#: loaded too, and its arrays of :data:`LOADED_MIN` points or more use the kernels.
LOADS_WITH: dict[str, tuple[str, ...]] = {"sesame_inverse": ("sesame",)}
_MODES = ("auto", "numpy", "compiled")
_LOADED: dict[str, ModuleType] = {}
_LOCK = threading.Lock()
_HAVE_NUMBA: bool | None = None
_ASKED: dict[str, int] = {}  # points asked of each family on the numpy path so far (auto mode)


def mode() -> str:
    """The kernel mode from ``EOSTOOL_KERNELS``: ``auto``, ``numpy`` or ``compiled``."""
    value = os.environ.get(KERNELS_ENV, "").strip().lower() or "auto"
    if value not in _MODES:
        msg = f"{KERNELS_ENV}={value!r} is not one of {', '.join(_MODES)}"
        raise UnsupportedError(msg)
    return value


def numba_installed() -> bool:
    """Whether numba can be imported (looked up once, without importing it)."""
    global _HAVE_NUMBA
    if _HAVE_NUMBA is None:
        _HAVE_NUMBA = importlib.util.find_spec("numba") is not None
    return _HAVE_NUMBA


def kernels(family: str, size: int, module: str | None = None) -> ModuleType | None:
    """The compiled kernels module of ``family`` (``eostool.eos.kernels.<family>``, or the companion
    module ``module`` of that family, loaded by the family's rule) when they should evaluate an array
    of ``size`` points, else None (use the numpy path)."""
    chosen = mode()
    if chosen == "numpy":
        return None
    if chosen == "auto":
        if family in _LOADED:
            return _load(module or family) if size >= LOADED_MIN else None
        asked = _ASKED.get(family, 0) + size  # a race between threads only delays the load a little
        _ASKED[family] = asked
        if asked < FIRST_LOAD_MIN.get(family, COMPILED_MIN) or not numba_installed():
            return None  # the count first: no numba look-up for small arrays
    elif not numba_installed():
        msg = f"{KERNELS_ENV}=compiled needs numba: pip install 'eostool[fast]'"
        raise UnsupportedError(msg)
    if module is not None:
        _load(family)
    return _load(module or family)


def _load(family: str) -> ModuleType:
    with _LOCK:
        module = _LOADED.get(family)
        if module is None:
            module = _LOADED[family] = importlib.import_module(f"eostool.eos.kernels.{family}")
            for other in LOADS_WITH.get(family, ()):
                _LOADED.setdefault(other, importlib.import_module(f"eostool.eos.kernels.{other}"))
        return module


#: The input types the kernels read as they are (others go through numpy's float64 conversion).
_KERNEL_DTYPES = (np.dtype(np.float64), np.dtype(np.float32))


def evaluate(
    family: str, values: tuple[Any, ...], choose: Callable[[ModuleType], Any], out: np.ndarray | None = None
) -> Any:
    """A look-up of ``values`` (array-likes, broadcast together) by a compiled kernel of ``family``,
    or :data:`NotImplemented` when the numpy path should do it (small arrays, no numba, inputs of
    other types, or ``choose(module)`` returning None: the numpy path is faster there).

    ``choose(module)`` gives ``(kernel, extra)``: ``kernel(*flat_inputs, *extra, out)`` writes the
    float64 results. float32 and float64 inputs are read as they are, without a float64 copy (a
    float32 kernel rounds float64 inputs to float32 itself, as the numpy path does); the output is a
    float64 array of the broadcast shape (a float when every value was a scalar), cut over the
    threads of :mod:`eostool.eos.parallel`, or ``out`` (a checked float64 or float32 array of that
    shape) written in place."""
    arrays = [v if isinstance(v, np.ndarray) else np.asarray(v) for v in values]
    if any(a.dtype not in _KERNEL_DTYPES for a in arrays):
        return NotImplemented
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays))
    except ValueError:
        return NotImplemented  # the numpy path says which shapes do not broadcast
    size = math.prod(shape)
    module = kernels(family, size)
    chosen = None if module is None else choose(module)
    if chosen is None:
        return NotImplemented
    kernel, extra = chosen
    from eostool.eos.parallel import split_into

    flat = [np.ravel(a) if a.shape == shape else np.ravel(np.broadcast_to(a, shape)) for a in arrays]
    given = out
    out = np.empty(size) if given is None else given.reshape(-1)
    split_into(lambda *parts: kernel(*parts[:-1], *extra, parts[-1]), flat, out)
    if given is not None:
        return given
    if all(a.ndim == 0 for a in arrays):
        return out.item()
    return out.reshape(shape)
