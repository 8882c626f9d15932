"""Compiled passes built by factories, cached on disk across processes, one cache per variant.

numba caches a jitted function under one index file per source function (its module, qualified
name and line); a factory's variants (the rates pass for each choice of terms, the mDBC pass for
each slip and floor, ...) are keyed there by signature and closure cells, and share the
signature. Its ``IndexDataCacheFile.save`` reads the index, takes the next free data file,
writes the index, then the data: two processes compiling two variants at once (two pytest
workers, a sweep's Dask workers) can both take the same data file, and the index can end up
pointing one variant's key at the other's machine code, which a later process would run without
complaint. So each variant is compiled under a name of its own (``name[variant]``), which gives
it an index file of its own: processes racing on one variant write the same code.
"""
from __future__ import annotations

import types
from functools import lru_cache

import numpy as np
from numba import njit
from numba.core.registry import CPUDispatcher


def cached_variant(py_func, variant: str, **options):
    """``py_func`` compiled with ``njit(cache=True, **options)`` under the qualified name
    ``qualname[variant]`` (``variant``: the factory's compile-time choices, as text)."""
    py_func.__qualname__ = f"{py_func.__qualname__}[{variant}]"
    return njit(cache=True, **options)(py_func)


@njit(cache=True, inline="always")
def pair_float(value):
    """The pair arithmetic's float: ``value`` itself in the double-precision passes; the
    single-precision variant (:func:`single_precision`) rounds it to float32 here. The passes
    take a pair's differences (positions, velocities) in the state's float64 and round the
    result once, so no separation loses digits to the size of the domain."""
    return value


@njit(inline="always")
def _pair_float32(value):
    return np.float32(value)


@lru_cache(maxsize=None)
def single_precision(function):
    """The single-precision variant of an ``@njit`` function (or of a pass's Python function):
    the same source, its float literals, float globals and float closure values taken as
    float32, the ``@njit`` functions it calls replaced by theirs, and :func:`pair_float`
    rounding to float32. numba types a float literal as float64, and float32 op float64 is
    float64, so without this a float32 argument would be computed in double precision anyway.
    One source of physics, two precisions (issue 26 item 5)."""
    dispatcher = isinstance(function, CPUDispatcher)
    py = function.py_func if dispatcher else function
    if py is pair_float.py_func:
        return _pair_float32
    names = dict(py.__globals__)
    for name in py.__code__.co_names:
        value = names.get(name)
        if isinstance(value, CPUDispatcher):
            names[name] = single_precision(value)
        elif type(value) is float:
            names[name] = np.float32(value)
    cells = None
    if py.__closure__:
        cells = tuple(types.CellType(np.float32(c.cell_contents) if type(c.cell_contents) is float
                                     else c.cell_contents) for c in py.__closure__)
    consts = tuple(np.float32(c) if type(c) is float else c for c in py.__code__.co_consts)
    single = types.FunctionType(py.__code__.replace(co_consts=consts), names, py.__name__, py.__defaults__, cells)
    single.__qualname__ = py.__qualname__
    if dispatcher:  # a helper: inlined into the pass that calls it, not cached on its own
        options = {k: v for k, v in function.targetoptions.items() if k not in ("nopython", "cache", "boundscheck")}
        single = njit(**options)(single)
    return single
