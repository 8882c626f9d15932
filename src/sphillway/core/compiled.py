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

from numba import njit


def cached_variant(py_func, variant: str, **options):
    """``py_func`` compiled with ``njit(cache=True, **options)`` under the qualified name
    ``qualname[variant]`` (``variant``: the factory's compile-time choices, as text)."""
    py_func.__qualname__ = f"{py_func.__qualname__}[{variant}]"
    return njit(cache=True, **options)(py_func)
