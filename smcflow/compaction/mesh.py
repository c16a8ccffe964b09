"""Beam mesh of a stack and its unilateral constraints (thesis §3.3.2, Eqs. (3.15)–(3.17)).

Nodes sit at bundle ends and at overlap points; elements join consecutive nodes of a bundle
(nodes closer than 1e-9 of the bundle length are merged, so no element has zero length). Each
overlap (i below j, node p on i, node q on j) gives three rows, Eq. (3.16):

* bottom platen under p:   g = z_i + V_p                      ≥ 0
* bundle on bundle:        g = z_j − z_i − e_i + V_q − V_p    ≥ 0   (Eq. (3.15))
* top platen over q:       g = H + c − z_j − e_j − V_q − τ    ≥ 0

and each bundle end gets a bottom and a top row. V is the upward deflection of the neutral fibre,
z the bottom altitude of the bundle in the bulky stack (``layer × e``), H the bulky stack height,
c an optional initial clearance over the stack and τ ≥ 0 the travel of the platen.
**The bottom platen stays, the top platen moves down by τ**: only the gap between the platens
matters, so moving both by ±τ/2 (the thesis' choice, §3.3.3) gives the same φ path
φ = φ*/(1 − τ/H) = φ*/(1 + U/H) (Eq. (3.26), U = −τ).
Forces λ ≥ 0 are compressive and conjugate to the gaps: K V = Cᵀ λ.
"""
from __future__ import annotations

import hashlib
import numbers
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from smcflow.compaction._jit import kernel
from smcflow.errors import InputError
from smcflow.mesostructure.stack import Stack
from smcflow.quantities import integer

__all__ = ["ContactMesh", "build_mesh", "dropped_gaps", "stack_digest", "BOTTOM", "CONTACT", "TOP"]

BOTTOM, CONTACT, TOP = 0, 1, 2


@dataclass(frozen=True)
class ContactMesh:
    """Nodes, bundles and constraint rows of a stack.

    Attributes
    ----------
    node_s : ndarray (nn,)
        Curvilinear abscissa of each node on its bundle, m (sorted within a bundle).
    node_bundle : ndarray (nn,) of int
    bundle_start : ndarray (nb + 1,) of int
        Nodes of bundle b are ``bundle_start[b]:bundle_start[b+1]``; the first is the start end.
    con_node : ndarray (nc, 2) of int
        Nodes of each row (second is −1 for platen rows).
    con_coef : ndarray (nc, 2)
        ∂g/∂V of each row at those nodes (±1).
    con_g0 : ndarray (nc,)
        Gap in the bulky state, m.
    con_rate : ndarray (nc,)
        ∂g/∂τ (−1 for top-platen rows, 0 otherwise).
    con_kind : ndarray (nc,) of int
        BOTTOM, CONTACT or TOP.
    con_pair : ndarray (nc,) of int
        Index of the overlap in ``stack.pairs`` (−1 for end rows).
    height : float
        Initial gap between the platens H + c, m.
    height_bulky : float
        Bulky stack height H, m.
    volume : float
        Bundle volume Σ l w e, m³.
    area : float
        Domain area L², m².
    height_solid : float
        Thickness of the thickest column of crossed bundles, max (e_i + e_j), m: the three rows
        of a crossing sum to H + c − τ − e_i − e_j whatever the deflections, so the platens
        cannot come closer than this (the crossing is crushed solid).
    dropped : ndarray of int or None
        Indices (into ``stack.pairs``) of the crossings left out by ``max_layer_gap``.
    stack_digest : str
        :func:`stack_digest` of the stack it was built from ('' if not known), so that a solver
        given this mesh with another stack can refuse it.
    """

    node_s: np.ndarray
    node_bundle: np.ndarray
    bundle_start: np.ndarray
    con_node: np.ndarray
    con_coef: np.ndarray
    con_g0: np.ndarray
    con_rate: np.ndarray
    con_kind: np.ndarray
    con_pair: np.ndarray
    height: float
    height_bulky: float
    volume: float
    area: float
    height_solid: float = 0.0
    dropped: np.ndarray | None = None
    stack_digest: str = ""

    @property
    def n_nodes(self) -> int:
        return int(self.node_s.size)

    @property
    def n_bundles(self) -> int:
        return int(self.bundle_start.size - 1)

    @property
    def n_constraints(self) -> int:
        return int(self.con_g0.size)

    def phi(self, tau):
        """Bundle volume fraction at platen travel τ, V/(L² (H + c − τ)), Eq. (3.26)."""
        return self.volume / (self.area * (self.height - np.asarray(tau, float)))

    @property
    def phi_solid(self) -> float:
        """Volume fraction at which the platens reach :attr:`height_solid` (unreachable)."""
        return self.volume / (self.area * self.height_solid) if self.height_solid > 0 else np.inf

    def tau(self, phi):
        """Platen travel that gives the volume fraction φ (inverse of :meth:`phi`), m."""
        return self.height - self.volume / (self.area * np.asarray(phi, float))

    def gaps(self, v: np.ndarray, tau: float) -> np.ndarray:
        """All gaps g = g0 + C V + τ ∂g/∂τ for nodal deflections ``v``, m."""
        n0, c0, n1, c1 = self._entries
        return _gaps(self.con_g0, n0, c0, n1, c1, self.con_rate, np.ascontiguousarray(v, float), float(tau))

    @cached_property
    def _entries(self):
        """Each row's two (node, ∂g/∂V) entries as contiguous arrays, the second (0, 0.0) for a
        platen row (a term that adds exactly zero: :func:`_gaps` needs no branch)."""
        n1 = self.con_node[:, 1]
        platen = n1 < 0
        return (np.ascontiguousarray(self.con_node[:, 0]), np.ascontiguousarray(self.con_coef[:, 0]),
                np.where(platen, 0, n1), np.where(platen, 0.0, self.con_coef[:, 1]))

    def constraint_matrix(self, dofs_per_node: int = 1):
        """Sparse C (nc × nn·d) acting on the V DoFs, Eq. (3.17)."""
        from scipy.sparse import csr_matrix
        nc = self.n_constraints
        rows = np.repeat(np.arange(nc), 2)
        cols = self.con_node.ravel()
        vals = self.con_coef.ravel()
        m = cols >= 0
        return csr_matrix((vals[m], (rows[m], dofs_per_node * cols[m])),
                          shape=(nc, dofs_per_node * self.n_nodes))


@kernel
def _gaps(g0, n0, c0, n1, c1, rate, v, tau):
    """g = g0 + C V + τ ∂g/∂τ row by row, Eq. (3.17) (the sums in numpy's order: the same bits)."""
    g = np.empty(g0.size)
    for i in range(g0.size):
        g[i] = g0[i] + c0[i] * v[n0[i]] + c1[i] * v[n1[i]] + rate[i] * tau
    return g


def stack_digest(stack: Stack) -> str:
    """A digest of what a mesh is built from: the bundles (centres, orientations, sizes), their
    layers and the domain side."""
    h = hashlib.sha1()
    for a in (stack.x, stack.y, stack.theta, stack.length, stack.width, stack.thickness, stack.layer):
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(np.float64(stack.size).tobytes())
    return h.hexdigest()


def build_mesh(stack: Stack, top_clearance: float = 0.0, max_layer_gap: int | None = None) -> ContactMesh:
    """Mesh a stack: nodes, elements (implicit: consecutive nodes) and constraint rows.

    Parameters
    ----------
    stack : Stack
        The bulky stack (crossings ``pairs``/``abscissae``, ``layer``).
    top_clearance : float
        Initial gap between the top platen and the top of the stack, m (0: the platen touches
        the highest bundles, the thesis' bulky state).
    max_layer_gap : int, optional
        Leave out the crossings of bundles this many layers apart or more (the thesis listing's
        ``REDUCTION = 20``): a smaller problem, exact only if those bundles never meet — check with
        :func:`dropped_gaps` after the run. Default: keep every crossing.

    Raises
    ------
    InputError
        If the stack has no crossing, or its arrays are inconsistent.
    """
    pairs, absc, length, layer, dropped = _checked_crossings(stack, top_clearance, max_layer_gap)
    n = stack.n
    e_layer = float(np.max(stack.thickness))
    z = layer * e_layer
    thick = np.asarray(stack.thickness, float)
    height_bulky = float((layer.max() + 1) * e_layer)
    node_s, node_bundle, bundle_start, (end0, end1, p, q) = _nodes(n, pairs, absc, length)
    H = height_bulky + float(top_clearance)
    kinds, nodes, coefs, g0, rate, pair_id = _rows(pairs, (end0, end1, p, q), z, thick, H)
    con_g0 = np.concatenate(g0)
    # exact zeros for touching surfaces (layer arithmetic in floating point)
    con_g0[np.abs(con_g0) < 1e-12 * e_layer] = 0.0
    if np.any(con_g0 < 0):
        raise InputError("stack: bundles interpenetrate in the bulky state (a crossing between bundles "
                         "less than one thickness apart); check the layers")
    i, j = pairs[:, 0], pairs[:, 1]
    vol = float(np.sum(length * np.asarray(stack.width, float) * thick))
    return ContactMesh(node_s=node_s, node_bundle=node_bundle.astype(np.int64),
                       bundle_start=bundle_start.astype(np.int64),
                       con_node=np.concatenate(nodes).astype(np.int64), con_coef=np.concatenate(coefs),
                       con_g0=con_g0, con_rate=np.concatenate(rate), con_kind=np.concatenate(kinds),
                       con_pair=np.concatenate(pair_id).astype(np.int64), height=H,
                       height_bulky=height_bulky, volume=vol, area=float(stack.size) ** 2,
                       height_solid=float(np.max(thick[i] + thick[j])), dropped=dropped,
                       stack_digest=stack_digest(stack))


def checked_stack(stack) -> Stack:
    """``stack`` if it is a stack of bundles that compaction can mesh, else :class:`InputError`."""
    if not isinstance(stack, Stack):
        raise InputError(f"stack: expected a smcflow.mesostructure.Stack (e.g. generate_stack(...)), got "
                         f"{type(stack).__name__}")
    if stack.shape == "disk":
        raise InputError("stack: a stack of disks has no bundle axis to mesh as beams; compaction takes "
                         "bundles (generate_stack, or its tape and polyline shapes)")
    return stack


def _checked_crossings(stack, top_clearance, max_layer_gap):
    """The stack's crossings (pairs, abscissae), lengths and layers, checked; the crossings left
    out by ``max_layer_gap`` (None: none). (pairs, absc, length, layer, dropped)."""
    checked_stack(stack)
    n = stack.n
    pairs = np.asarray(stack.pairs, dtype=np.int64).reshape(-1, 2)
    absc = np.asarray(stack.abscissae, float).reshape(-1, 2)
    if n == 0:
        raise InputError("stack: expected at least one bundle, got an empty stack")
    if pairs.shape[0] == 0:
        raise InputError("stack: it has no crossings, so there is no contact to compact; "
                         "use more or longer bundles or a smaller domain")
    if absc.shape != pairs.shape:
        raise InputError(f"stack.abscissae: expected shape {pairs.shape}, got {absc.shape}")
    if np.any(pairs[:, 0] >= pairs[:, 1]) or pairs.min() < 0 or pairs.max() >= n:
        raise InputError("stack.pairs: expected (i, j) with 0 <= i < j < n (i below j)")
    length = np.asarray(stack.length, float)
    if np.any(absc < -1e-9 * length[pairs]) or np.any(absc > length[pairs] * (1 + 1e-9)):
        raise InputError("stack.abscissae: expected abscissae within [0, length] of each bundle")
    if not (isinstance(top_clearance, numbers.Real) and np.isfinite(top_clearance) and top_clearance >= 0):
        raise InputError(f"top_clearance: expected a clearance >= 0 in m, got {top_clearance!r}")
    layer = np.asarray(stack.layer, np.int64)
    if np.any(layer[pairs[:, 1]] <= layer[pairs[:, 0]]):
        raise InputError("stack.layer: expected the upper bundle of every crossing on a higher layer than "
                         "the lower one")
    dropped = None
    if max_layer_gap is not None:
        max_layer_gap = integer("max_layer_gap", max_layer_gap, 1)      # a number of layers
        keep = (layer[pairs[:, 1]] - layer[pairs[:, 0]]) < max_layer_gap
        dropped = np.flatnonzero(~keep)
        pairs, absc = pairs[keep], absc[keep]
        if pairs.shape[0] == 0:
            raise InputError(f"max_layer_gap: {max_layer_gap} leaves no crossing")
    return pairs, absc, length, layer, dropped


def _nodes(n, pairs, absc, length):
    """Nodes of the bundles: both ends and one per crossing side, sorted by bundle and abscissa,
    coincident ones merged. (node_s, node_bundle, bundle_start, (end0, end1, p, q)): the nodes of
    the start and end of each bundle and of the lower (p) and upper (q) side of each crossing."""
    m = pairs.shape[0]
    # raw nodes: 2 ends per bundle + one per crossing side
    raw_b = np.concatenate([np.arange(n), np.arange(n), pairs[:, 0], pairs[:, 1]])
    raw_s = np.concatenate([np.zeros(n), length, np.clip(absc[:, 0], 0, length[pairs[:, 0]]),
                            np.clip(absc[:, 1], 0, length[pairs[:, 1]])])
    order = np.lexsort((raw_s, raw_b))
    sb, ss = raw_b[order], raw_s[order]
    new = np.ones(sb.size, bool)
    new[1:] = (sb[1:] != sb[:-1]) | (ss[1:] - ss[:-1] > 1e-9 * length[sb[1:]])
    node_id_sorted = np.cumsum(new) - 1
    raw_node = np.empty(sb.size, np.int64)
    raw_node[order] = node_id_sorted
    node_s = ss[new]
    node_bundle = sb[new]
    bundle_start = np.searchsorted(node_bundle, np.arange(n + 1))
    # a merged node keeps the abscissa of its first member: force the start end to s = 0
    end0 = raw_node[:n]
    end1 = raw_node[n:2 * n]
    p = raw_node[2 * n:2 * n + m]
    q = raw_node[2 * n + m:]
    return node_s, node_bundle, bundle_start, (end0, end1, p, q)


def _rows(pairs, ends_and_sides, z, thick, H):
    """The constraint rows (kinds, nodes, coefficients, initial gaps, rates, crossing), Eq. (3.17):
    per crossing the bottom platen under p, bundle j on bundle i, the top platen over q; per bundle
    end the bottom and the top platen."""
    end0, end1, p, q = ends_and_sides
    n, m = end0.size, pairs.shape[0]
    i, j = pairs[:, 0], pairs[:, 1]
    kinds, nodes, coefs, g0, rate, pair_id = [], [], [], [], [], []
    ar = np.arange(m)
    # bottom platen under p
    kinds.append(np.full(m, BOTTOM)); nodes.append(np.c_[p, -np.ones(m, np.int64)])
    coefs.append(np.c_[np.ones(m), np.zeros(m)]); g0.append(z[i]); rate.append(np.zeros(m)); pair_id.append(ar)
    # bundle j on bundle i
    kinds.append(np.full(m, CONTACT)); nodes.append(np.c_[q, p])
    coefs.append(np.c_[np.ones(m), -np.ones(m)]); g0.append(z[j] - z[i] - thick[i]); rate.append(np.zeros(m))
    pair_id.append(ar)
    # top platen over q
    kinds.append(np.full(m, TOP)); nodes.append(np.c_[q, -np.ones(m, np.int64)])
    coefs.append(np.c_[-np.ones(m), np.zeros(m)]); g0.append(H - z[j] - thick[j]); rate.append(-np.ones(m))
    pair_id.append(ar)
    # bundle ends
    ends = np.concatenate([end0, end1])
    be = np.concatenate([np.arange(n), np.arange(n)])
    ne = ends.size
    kinds.append(np.full(ne, BOTTOM)); nodes.append(np.c_[ends, -np.ones(ne, np.int64)])
    coefs.append(np.c_[np.ones(ne), np.zeros(ne)]); g0.append(z[be]); rate.append(np.zeros(ne))
    pair_id.append(-np.ones(ne, np.int64))
    kinds.append(np.full(ne, TOP)); nodes.append(np.c_[ends, -np.ones(ne, np.int64)])
    coefs.append(np.c_[-np.ones(ne), np.zeros(ne)]); g0.append(H - z[be] - thick[be]); rate.append(-np.ones(ne))
    pair_id.append(-np.ones(ne, np.int64))
    return kinds, nodes, coefs, g0, rate, pair_id


def dropped_gaps(mesh: ContactMesh, stack: Stack, deflection: np.ndarray) -> np.ndarray:
    """Gaps of the crossings left out by ``max_layer_gap`` for the node deflections ``deflection``, m.

    V is interpolated linearly along each bundle between its nodes (exact for the shear model).
    A negative value means the reduced problem let two bundles interpenetrate there.
    """
    if mesh.dropped is None or mesh.dropped.size == 0:
        return np.zeros(0)
    pairs = np.asarray(stack.pairs, np.int64).reshape(-1, 2)[mesh.dropped]
    absc = np.asarray(stack.abscissae, float).reshape(-1, 2)[mesh.dropped]
    v = np.asarray(deflection, float)

    def at(b, s_):
        out = np.empty(b.size)
        for k, (bb, ss) in enumerate(zip(b, s_)):
            lo, hi = mesh.bundle_start[bb], mesh.bundle_start[bb + 1]
            out[k] = np.interp(ss, mesh.node_s[lo:hi], v[lo:hi])
        return out

    layer = np.asarray(stack.layer, np.int64)
    e_layer = float(np.max(stack.thickness))
    thick = np.asarray(stack.thickness, float)
    i, j = pairs[:, 0], pairs[:, 1]
    return (layer[j] - layer[i]) * e_layer - thick[i] + at(j, absc[:, 1]) - at(i, absc[:, 0])
