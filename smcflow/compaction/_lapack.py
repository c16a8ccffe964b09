"""The dense solve of the border: LAPACK's ``dgesv`` called directly from compiled code.

It is the routine that numba's ``np.linalg.solve`` calls (scipy's LAPACK, through
``scipy.linalg.cython_lapack``), on the same column-major copy of the matrix: the solution is
bitwise the same. Called directly, it compiles in a fraction of the time: numba's ``solve``
types and lowers its checks of shapes and dimensions, the copies of a 1-D or 2-D right-hand
side and their error messages, ~4 s of the event loop's compile on an empty cache.
"""
from __future__ import annotations

import ctypes

import numpy as np
from llvmlite import binding as llvm
from numba.core import config, types
from numba.extending import get_cython_function_address

from smcflow.compaction._jit import inner

__all__ = ["dense_solve"]

#: dgesv(n, nrhs, a, lda, ipiv, b, ldb, info): Fortran, every argument by reference
_ADDRESS = get_cython_function_address("scipy.linalg.cython_lapack", "dgesv")
if config.DISABLE_JIT:      # plain Python (debugging): the same routine through ctypes
    _dgesv = ctypes.CFUNCTYPE(None, *[ctypes.c_void_p] * 8)(_ADDRESS)
else:
    # called by a symbol's name, which this process resolves to the routine's address (as numba's own
    # helpers are): machine code that holds an address could not be cached on disk
    llvm.add_symbol("smcflow_dgesv", _ADDRESS)
    _dgesv = types.ExternalFunction("smcflow_dgesv", types.void(*[types.voidptr] * 8))


@inner
def dense_solve(A, k, b):
    """Solve A[:k, :k] y = b[:k] (LU with partial pivoting); ``b`` is overwritten by y.

    False, with ``b`` undefined, when the matrix is singular to machine precision or ``A[:k, :k]``
    or ``b`` holds an inf or a NaN (where ``np.linalg.solve`` raises).
    """
    a = np.empty(k * k)
    finite = True
    for j in range(k):
        finite &= np.isfinite(b[j])
        for i in range(k):
            a[j * k + i] = A[i, j]          # column-major, as LAPACK reads it
            finite &= np.isfinite(A[i, j])
    if not finite:
        return False
    dims = np.full(1, k, np.int32)          # n = lda = ldb
    nrhs = np.ones(1, np.int32)
    info = np.zeros(1, np.int32)
    ipiv = np.empty(max(k, 1), np.int32)
    _dgesv(dims.ctypes, nrhs.ctypes, a.ctypes, dims.ctypes, ipiv.ctypes, b.ctypes, dims.ctypes, info.ctypes)
    return info[0] == 0
