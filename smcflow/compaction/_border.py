"""Dense arrays of a bordered factorisation: the Schur complement S of the border, the solved
border columns Z = M0⁻¹ E and per-slot vectors (the contact-space solver; the spring network keeps
its own compiled counterparts in :mod:`smcflow.compaction._network`)."""
from __future__ import annotations

import numpy as np


def grow_border(S, Z, vecs, k):
    """Arrays with room for slot ``k`` (capacity doubled when full): returns (S, Z, vecs)."""
    if k < S.shape[0]:
        return S, Z, vecs
    cap = 2 * S.shape[0]
    s = np.zeros((cap, cap))
    s[:k, :k] = S[:k, :k]
    z = np.zeros((Z.shape[0], cap))
    z[:, :k] = Z[:, :k]
    grown = []
    for v in vecs:
        a = np.zeros(cap)
        a[:k] = v[:k]
        grown.append(a)
    return s, z, tuple(grown)


def move_slot(S, Z, vecs, src, dst):
    """Copy border slot ``src`` into ``dst`` (in place), over the slots 0..src."""
    S[dst, :src + 1] = S[src, :src + 1]
    S[:src + 1, dst] = S[:src + 1, src]
    S[dst, dst] = S[src, src]
    Z[:, dst] = Z[:, src]
    for v in vecs:
        v[dst] = v[src]
