"""The beam models' contact-space runs, with every base matrix they factorise recorded (the
counterpart of ``_shear_bases.py`` for ``smcflow.compaction._contact_space``).

The contact-space path refactorises its matrix M0 by ``ContactSpace.refactor`` (SuperLU); that
call is wrapped (the solver's own call, unchanged), so that a recorder sees each new base.
"""
from __future__ import annotations

import contextlib
import time

from smcflow.compaction import _contact_space as csm


@contextlib.contextmanager
def recording_bases(on_base):
    """Within the block, ``on_base(cs, M0, seconds)`` is called after every refactorisation that
    factorised a matrix: ``cs`` the ``ContactSpace`` on its new base (``base_keys``, ``lu``, ``b0``),
    ``M0`` the matrix SuperLU factorised, ``seconds`` the refactorisation's wall time."""
    real_refactor, real_splu = csm.ContactSpace.refactor, csm.splu
    factorised = []

    def splu(M, **kw):
        factorised.append(M)
        return real_splu(M, **kw)

    def refactor(cs):
        factorised.clear()
        t = time.perf_counter()
        real_refactor(cs)
        seconds = time.perf_counter() - t
        if cs.lu is not None:
            on_base(cs, factorised[-1], seconds)

    csm.ContactSpace.refactor, csm.splu = refactor, splu
    try:
        yield
    finally:
        csm.ContactSpace.refactor, csm.splu = real_refactor, real_splu
