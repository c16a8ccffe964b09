"""Event-driven compaction of a stack of beams with unilateral contacts (thesis §3.3.3).

Between two contact events the problem is linear (Eqs. (3.20)–(3.22)): the rates dV/dτ, dλ/dτ
solve the active system, gaps evolve as g + τ ġ (Eqs. (3.23)–(3.24)), and the platen travels to
the next event, Eq. (3.25): an open row closes (gap → 0) **or an active row's force would turn
tensile (λ → 0) and the contact is released**. The path is the exact piecewise-linear solution of
the quasi-static frictionless problem min ½VᵀKV s.t. g(V, τ) ≥ 0 for every τ; the run stops at
the platen travel of the target φ, Eq. (3.26).

Design for speed (why this is not the thesis' algorithm)
--------------------------------------------------------
The listing re-extracts, renumbers (RCM) and refactorises the whole KKT system at every event.
Here:

* K is block-diagonal per bundle and its clamped inverse G has a closed form (exact for the
  beam elements, :func:`smcflow.compaction.beam.cantilever_flexibility`), so the problem is posed
  in **contact space**: unknowns are the force rates of the active rows plus the rigid-mode rates
  of the bundles; the operator is C_A G C_Aᵀ bordered by the rigid modes. Nothing of size
  "all DoFs" is factorised, and deflections follow from forces in O(n) by prefix sums.
* An event changes this operator by one row/column. It is kept as a bordered extension of the
  last factorised operator (one sparse triangular solve per event plus a small dense Schur
  complement, :mod:`smcflow.compaction._contact_space`), and refactorised only when the border
  has grown (every ``refactor_every`` events at most).
* The gap rates of every row and the next event are found in one pass (numba), over the
  candidate rows only: a row whose gap exceeds a band cannot close before the platen has
  travelled band / (largest closing rate), a rigorous bound tracked as a budget.
* **Shear model: the spring network.** A shear bundle is a chain of springs, so the rate problem
  is a resistor network (node rates = potentials, platen rows = prescribed values, contacts =
  tied nodes, force rates = currents) whose matrix is a sparse SPD graph Laplacian over groups of
  tied nodes; it is factorised by QDLDL and updated by the same bordering
  (:mod:`smcflow.compaction._network`). On the thesis' 600 bundles its factor holds 79 k non-zeros
  against 1.2 M for the LU factors of the contact-space matrix; the path is the same (tests).
  Its node rates are piecewise linear between loaded nodes, so they are evaluated at the nodes
  of the candidate rows only, and by the maximum principle −1 ≤ dV/dτ ≤ 0: no row closes faster
  than the platen. Its event loop is compiled end to end (:mod:`smcflow.compaction._network_path`:
  border updates, solve, rates, next event, over arrays aligned with the candidate rows) and
  returns to Python only to refresh the candidates, to refactorise and at record points; an
  event that hangs a bundle with no other active row on one row changes no other rate (the
  bundle carries no load) and skips the solve.

Rigid modes. A bundle is held only by its contacts, so K has rigid modes; the operator carries
only the **controlled** ones: translation once the bundle has one active node, rotation (bending,
Timoshenko) once it has two distinct active nodes. A bundle held at a single node carries no load
(equilibrium forces its contact force rate to zero) and its rotation is free: its rotation rate is
set to zero, i.e. it translates with its support (the listing's tiny spring on every DoF instead
lets it pivot). A bundle with no active contact does not move. Two nodes resting on bundles that
are themselves held only by this bundle still leave a zero-energy pivot (a mechanism); a vanishing
regularisation of the rotation rates (1e-10 of the bundle's flexibility scale,
``_contact_space.ETA_ROTATION``) resolves it the same way, and one step of iterative refinement per
event (beams only) keeps the determined rates exact. Verified against OSQP on the same QP (tests).

Degenerate points (several rows touching without load) are resolved by Murty's least-index rule;
a row toggled repeatedly by zero steps triggers a refactorisation (round-off of the updated
factorisation), and, as a last resort, is held open until the platen moves.

Known limit: the pure Euler–Bernoulli model ("bending") is ill-conditioned on real stacks (nodes
microns apart make elements of stiffness EI/l_e³ ~ 1e12 × the bundle's): use Timoshenko with a
small Ψ, as the thesis does for its bending series (Fig. 3.19).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from smcflow.compaction import _kernels as kr
from smcflow.compaction import _network_path as npath
from smcflow.compaction import _policy as pol
from smcflow.compaction._contact_space import ContactSpace
from smcflow.compaction._network import ShearNetwork
from smcflow.compaction.beam import BeamModel
from smcflow.compaction.mesh import CONTACT, TOP, ContactMesh, build_mesh
from smcflow.errors import ConvergenceError, InputError
from smcflow.mesostructure.stack import Stack

__all__ = ["CompactionState", "CompactionResult", "compact"]


@dataclass(frozen=True)
class CompactionState:
    """Equilibrium state at one platen position.

    Attributes
    ----------
    phi, tau : float
        Volume fraction and platen travel (m).
    deflection : ndarray (nn,)
        Upward deflection V of every node, m.
    rotation : ndarray (nn,) or None
        Section rotation θ (bending/Timoshenko), rad.
    force : ndarray (nc,)
        Compressive force λ of every constraint row, N (0 on open rows; ≥ 0 unless the run
        was made with ``release=False``).
    gap : ndarray (nc,)
        Gap of every row, m.
    """

    phi: float
    tau: float
    deflection: np.ndarray
    rotation: np.ndarray | None
    force: np.ndarray
    gap: np.ndarray
    mesh: ContactMesh = field(repr=False)

    @property
    def contact_forces(self) -> np.ndarray:
        """Forces of the loaded bundle-on-bundle contacts (λ > 0), N."""
        m = (self.mesh.con_kind == CONTACT) & (self.force > 0)
        return self.force[m]

    @property
    def platen_force(self) -> float:
        """Resultant force on the top platen, N."""
        return float(self.force[self.mesh.con_kind == TOP].sum())


@dataclass(frozen=True)
class CompactionResult:
    """Path of a compaction run.

    Attributes
    ----------
    tau, phi, platen_force : ndarray (n_events,)
        Platen travel (m), volume fraction and top-platen force (N) after each event.
    active : ndarray (n_events,)
        Number of active rows (contacts with bundles or platens).
    contacts : ndarray (n_events,)
        Number of active bundle-on-bundle contacts.
    kind : ndarray (n_events,)
        1: a row closed, 2: a contact was released.
    states : list of CompactionState
        States at the requested φ values (the last one is the final state).
    mesh : ContactMesh
    model : BeamModel
    seconds : float
        Wall time of the solver (mesh included).
    refactorizations : int
    """

    tau: np.ndarray
    phi: np.ndarray
    platen_force: np.ndarray
    active: np.ndarray
    contacts: np.ndarray
    kind: np.ndarray
    states: list
    mesh: ContactMesh = field(repr=False)
    model: BeamModel = field(repr=False)
    seconds: float = 0.0
    refactorizations: int = 0
    factor_seconds: float = 0.0

    @property
    def final(self) -> CompactionState:
        return self.states[-1]

    @property
    def events(self) -> int:
        return int(self.tau.size)

    @property
    def releases(self) -> int:
        return int(np.sum(self.kind == 2))


def compact(stack: Stack, model: BeamModel, phi_target: float, *, record_phi=(),
            top_clearance: float = 0.0, max_events: int | None = None, refactor_every: int | None = None,
            progress: bool = False, mesh: ContactMesh | None = None, release: bool = True,
            bond_touching: bool = False, network: bool | None = None) -> CompactionResult:
    """Compact a bulky stack between flat platens up to the volume fraction ``phi_target``.

    Parameters
    ----------
    stack : Stack
        Bulky stack; its crossings become nodes, Eqs. (3.15)–(3.17).
    model : BeamModel
        Beam kinematics and moduli, Eqs. (3.41)–(3.43).
    phi_target : float
        Final bundle volume fraction (above the bulky one, below 1).
    record_phi : sequence of float
        Volume fractions at which the full state is stored (plus the final one).
    top_clearance : float
        Initial gap over the stack, m (0 = bulky state, platen on the highest bundles).
    max_events : int, optional
        Stop with :class:`ConvergenceError` beyond this number of events (default 50 per row).
    refactor_every : int, optional
        Largest border of the updated factorisation before refactorising (shear model on 600
        bundles: 128 on the spring network, 96 in contact space, growing as the square root of the
        stack; 16 for bending/Timoshenko, whose operator is less well conditioned).
    progress : bool
        Show a tqdm bar over φ.
    mesh : ContactMesh, optional
        A mesh already built from ``stack`` (``top_clearance`` is then ignored).
    release : bool
        Release a contact whose force would turn tensile (the exact path). ``False`` reproduces
        the thesis listing, whose contacts never open (forces may become tensile).
    bond_touching : bool
        Make every touching row active (at the start and after each event), as the listing does
        (``False``: a row enters the active set only when it is pressed).
    network : bool, optional
        Shear model only: solve the rate problem as a spring network with an updated sparse
        Cholesky factorisation (:mod:`smcflow.compaction._network`, the default) rather than in
        contact space (``False``; both give the same path).

    Returns
    -------
    CompactionResult
    """
    # the dense border solves are small: threaded BLAS only spins (badly so on a loaded machine)
    from threadpoolctl import threadpool_limits
    with threadpool_limits(limits=1, user_api="blas"):
        return _compact(stack, model, phi_target, record_phi=record_phi, top_clearance=top_clearance,
                        max_events=max_events, refactor_every=refactor_every, progress=progress, mesh=mesh,
                        release=release, bond_touching=bond_touching, network=network)


def _compact(stack, model, phi_target, *, record_phi, top_clearance, max_events, refactor_every, progress,
             mesh, release, bond_touching, network):
    t0 = time.perf_counter()
    if not isinstance(model, BeamModel):
        raise InputError(f"model: expected a BeamModel, got {type(model).__name__}")
    if mesh is None:
        mesh = build_mesh(stack, top_clearance)
    phi0 = float(mesh.phi(0.0))
    try:
        phi_target = float(phi_target)
    except (TypeError, ValueError):
        raise InputError(f"phi_target: expected a volume fraction, got {phi_target!r}") from None
    if not (phi0 < phi_target < 1.0):
        raise InputError(f"phi_target: expected a volume fraction above the bulky one of the stack "
                         f"(phi_initial = {phi0:.4g}) and below 1, got {phi_target!r}")
    if phi_target >= mesh.phi_solid:
        raise InputError(f"phi_target: {phi_target!r} cannot be reached with this stack: the platens would be "
                         f"{1e3 * float(mesh.height - mesh.tau(phi_target)):.4g} mm apart, less than two "
                         f"crossing bundles are thick ({1e3 * mesh.height_solid:.4g} mm); expected a volume "
                         f"fraction below {mesh.phi_solid:.4g} (use more bundles or a smaller domain)")
    rec = sorted({float(p) for p in record_phi if phi0 <= float(p) < phi_target}) + [phi_target]
    rec_tau = [float(mesh.tau(p)) for p in rec]
    rec_tau[0] = max(rec_tau[0], 0.0)
    gs, ei = model.rigidities(stack.width, stack.thickness)
    if network is None:
        network = model.kind == "shear"
    if refactor_every is None:
        # the refactorisation grows faster with the stack than the border's running cost
        refactor_every = (int((128 if network else 96) * max(1.0, np.sqrt(mesh.n_nodes / 6e4)))
                          if model.kind == "shear" else 16)
    if network and model.kind != "shear":
        raise InputError(f"network: the spring-network solver is for the shear model, got {model.kind!r}")
    nc, nn, nb = mesh.n_constraints, mesh.n_nodes, mesh.n_bundles
    if max_events is None:
        max_events = 50 * nc + 1000
    if network:
        cs = ShearNetwork(mesh, gs, capacity=refactor_every + 32)
        return _compact_network(mesh, model, cs, gs, ei, phi0, phi_target, rec_tau, max_events=max_events,
                                refactor_every=refactor_every, progress=progress, release=release,
                                bond_touching=bond_touching, t0=t0)
    cs = ContactSpace(mesh, gs, ei, model.rigid_modes)
    gap = mesh.con_g0.copy()
    lam = np.zeros(nc)
    modes = np.zeros((nb, 2))
    gap_rate = np.zeros(nc)
    lam_rate = np.zeros(nc)
    mode_rate = np.zeros((nb, 2))
    tau = 0.0
    tol_rate, tol_lam, tiny = _tolerances(mesh, cs)
    ev_tau, ev_phi, ev_force, ev_active, ev_contacts, ev_kind = [], [], [], [], [], []
    states = []
    is_contact = mesh.con_kind == CONTACT
    is_top = mesh.con_kind == TOP
    ir = 0
    bar = _PhiBar(progress, phi0, phi_target, model.kind)
    n_contacts, n_active = _bond_touching_rows(mesh, cs) if bond_touching else (0, 0)
    # candidate rows and their budget: see _policy
    band = mesh.height * pol.BAND_FRACTION
    cand = np.flatnonzero(gap <= band)
    # Node subset. Shear model: the node rates are piecewise linear between loaded nodes, so
    # they are only needed at the nodes of the candidate rows (which include the active ones),
    # and by the maximum principle of the spring network −1 ≤ dV/dτ ≤ 0 everywhere, so no row
    # closes faster than 1. Beams: all nodes (cubic pieces; the bound is taken over every node).
    subset = model.kind == "shear"
    ident = np.arange(nn, dtype=np.int64)

    starts = mesh.bundle_start[:-1]

    def node_subset(rows):
        if not subset:
            return ident, ident, mesh.bundle_start, mesh.node_s
        nodes = mesh.con_node[rows].ravel()
        # bundle starts too: their rates are the translation rates that rebuild V from λ
        nodes = np.unique(np.concatenate([nodes[nodes >= 0], starts]))
        nmap = np.full(nn, -1, np.int64)
        nmap[nodes] = np.arange(nodes.size)
        return nmap, nodes, np.searchsorted(mesh.node_bundle[nodes], np.arange(nb + 1)), mesh.node_s[nodes]

    def aligned(rows, nmap):
        """Node positions, ∂g/∂V and ∂g/∂τ of the candidate rows, aligned with them."""
        n1 = mesh.con_node[rows, 1]
        return (nmap[mesh.con_node[rows, 0]], np.where(n1 >= 0, nmap[np.maximum(n1, 0)], -1),
                mesh.con_coef[rows, 0].copy(), mesh.con_coef[rows, 1].copy(), mesh.con_rate[rows].copy())

    node_map, sub_nodes, sub_start, sub_s = node_subset(cand)
    cal = aligned(cand, node_map)
    budget = band
    passes_at = 0
    act = np.zeros(0, np.int64)
    # anti-cycling at degenerate points (_policy.degenerate_step)
    frozen = np.zeros(nc, np.bool_)
    st = np.zeros(pol.N_COUNTERS, np.int64)
    toggle_cnt = np.zeros(nc, np.int64)
    toggled = np.zeros(nc, np.int64)
    no_flags = np.zeros(0, np.int64)
    refine = model.kind != "shear"
    eta_sig = np.outer(cs.sigma, cs.eta)
    bstart = mesh.bundle_start[:-1]
    nonempty = mesh.bundle_start[1:] > bstart

    def residual(keys_, y_):
        """b − M y for the rate problem, from the beam responses (O(n))."""
        lr = np.zeros(nc)
        ckk = keys_ < nc
        lr[keys_[ckk]] = y_[ckk]
        mr = np.zeros((nb, 2))
        mkk = keys_[~ckk] - nc
        b_, i_ = np.divmod(mkk, 2)
        mr[b_, i_] = y_[~ckk] * cs.sigma[b_]
        a_ = keys_[ckk]
        Fr = kr.scatter_forces(a_, lr, mesh.con_node, mesh.con_coef, nn)
        dur = kr.node_rates(Fr, mesh.bundle_start, mesh.node_s, gs, ei, mr, cs.blen, np.zeros(nn))
        out = np.empty(keys_.size)
        n0_, n1_ = mesh.con_node[a_, 0], mesh.con_node[a_, 1]
        gr = mesh.con_rate[a_] + mesh.con_coef[a_, 0] * dur[n0_]
        m1 = n1_ >= 0
        gr[m1] += mesh.con_coef[a_[m1], 1] * dur[n1_[m1]]
        out[ckk] = -gr
        res0 = np.zeros(nb)
        res1 = np.zeros(nb)
        res0[nonempty] = np.add.reduceat(Fr, bstart[nonempty])
        res1[nonempty] = np.add.reduceat(Fr * mesh.node_s, bstart[nonempty]) / cs.blen[nonempty]
        mode_res = np.where(i_ == 0, res0[b_], res1[b_]) * cs.sigma[b_] - eta_sig[b_, i_] * y_[~ckk]
        out[~ckk] = -mode_res
        return out

    while True:
        if cs.border >= refactor_every or (st[pol.FORCE_REFACTOR] and cs.border):
            cs.refactor()
        st[pol.FORCE_REFACTOR] = 0
        keys, y = cs.solve()
        if refine:
            # the operator of beams with pivoting chains is ill-conditioned (regularised rotations):
            # one step of iterative refinement restores the exact rates
            keys, y = cs.refine(keys, y, residual)
        lam_rate[act] = 0.0
        ck = keys < nc
        act = keys[ck]
        lam_rate[act] = y[ck]
        mode_rate[:] = 0.0
        mk = keys[~ck] - nc
        mb, mi = np.divmod(mk, 2)
        mode_rate[mb, mi] = y[~ck] * cs.sigma[mb]
        while True:
            F = kr.scatter_forces_sub(act, lam_rate, mesh.con_node, mesh.con_coef, node_map, sub_s.size)
            du = kr.node_rates(F, sub_start, sub_s, gs, ei, mode_rate, cs.blen, np.empty(sub_s.size))
            bound = kr.closing_rate_bound(du)
            if subset:
                bound = max(bound, 1.0)
            step, row, kind = kr.scan_rows(cand, cal, gap, lam, lam_rate, cs.is_active, du, gap_rate, frozen,
                                           (tol_rate, tol_lam, bool(release)))
            reach = min(step, rec_tau[ir] - tau) if ir < len(rec_tau) else step
            if reach * bound <= budget:
                break
            # the step may pass an excluded row: refresh every gap from the deflections, new band
            n_ev = len(ev_tau)
            band = pol.next_band(band, n_ev - passes_at, cand.size)
            passes_at = n_ev
            v = _deflection(mesh, cs, gs, ei, act, lam, modes)
            gap = mesh.gaps(v, tau)
            gap[act] = np.maximum(gap[act], 0.0)
            cand = np.flatnonzero((gap <= band) | cs.is_active)
            node_map, sub_nodes, sub_start, sub_s = node_subset(cand)
            cal = aligned(cand, node_map)
            budget = band
        # stop/record points come first when reached before the event
        tau_event = tau + step
        while ir < len(rec_tau) and rec_tau[ir] <= tau_event:
            d = rec_tau[ir] - tau
            if d > 0:
                kr.advance(cand, gap, gap_rate, act, lam, lam_rate, d)
                modes += mode_rate * d
                tau = rec_tau[ir]
                budget -= d * bound
            states.append(_state(mesh, model, cs, gs, ei, tau, act, lam, modes))
            ir += 1
        if ir == len(rec_tau):
            break
        if row < 0:
            raise ConvergenceError("no further contact event and the target is not reached: the stack "
                                   "offers no resistance (check the stack)")
        d = tau_event - tau
        if d > 0:
            kr.advance(cand, gap, gap_rate, act, lam, lam_rate, d)
            modes += mode_rate * d
            tau = tau_event
            budget -= d * bound
        if not pol.degenerate_step(step, tiny, row, kind, st, toggled, toggle_cnt, frozen, no_flags, no_flags):
            raise ConvergenceError("the active-set path cycles at a degenerate point (zero steps)")
        if kind == 1:
            gap[row] = 0.0
            cs.activate(row)
            n_contacts += int(is_contact[row])
            n_active += 1
            if bond_touching:  # the listing's rule: every touching row is active
                for c in cand[(gap[cand] <= pol.TOUCH_GAP) & ~cs.is_active[cand]]:
                    cs.activate(c)
                    n_contacts += int(is_contact[c])
                    n_active += 1
        else:
            lam[row] = 0.0
            cs.deactivate(row)
            n_contacts -= int(is_contact[row])
            n_active -= 1
        ev_tau.append(tau)
        ev_phi.append(float(mesh.phi(tau)))
        ev_force.append(float(lam[act[is_top[act]]].sum()))
        ev_active.append(n_active)
        ev_contacts.append(n_contacts)
        ev_kind.append(kind)
        if len(ev_tau) > max_events:
            raise ConvergenceError(f"more than max_events = {max_events} events before phi_target; "
                                   f"reached phi = {ev_phi[-1]:.4g}")
        if len(ev_tau) % pol.PROGRESS_EVERY == 0:
            bar.update(ev_phi[-1], len(ev_tau), ev_active[-1])
    bar.close()
    return CompactionResult(tau=np.array(ev_tau), phi=np.array(ev_phi), platen_force=np.array(ev_force),
                            active=np.array(ev_active, np.int64), contacts=np.array(ev_contacts, np.int64),
                            kind=np.array(ev_kind, np.int8), states=states, mesh=mesh, model=model,
                            seconds=time.perf_counter() - t0, refactorizations=cs.refactor_count,
                            factor_seconds=cs.factor_seconds)


def _compact_network(mesh, model, cs, gs, ei, phi0, phi_target, rec_tau, *, max_events, refactor_every, progress,
                     release, bond_touching, t0):
    """The shear path on the spring network: the compiled event loop (:mod:`._network_path`)
    driven from here for the candidate refresh, the refactorisations and the record points."""
    nc, nb = mesh.n_constraints, mesh.n_bundles
    tol_rate, tol_lam, tiny = _tolerances(mesh, cs)
    path = npath.PathState(lam=np.zeros(nc), modes=np.zeros((nb, 2)), mode_rate=np.zeros(nb),
                           frozen=np.zeros(nc, np.bool_), toggle_cnt=np.zeros(nc, np.int64),
                           toggled=np.zeros(nc, np.int64), st=np.zeros(pol.N_COUNTERS, np.int64), fs=np.zeros(3),
                           ev=np.zeros((4096, 4)), ev_kind=np.zeros(4096, np.int8))
    lam, modes, frozen, st, fs = path.lam, path.modes, path.frozen, path.st, path.fs
    bar = _PhiBar(progress, phi0, phi_target, model.kind)
    opts = npath.LoopOptions(kappa=float(cs.kappa), refactor_every=int(refactor_every), tol_rate=float(tol_rate),
                             tol_lam=float(tol_lam), tiny=float(tiny), release=bool(release),
                             bond_touching=bool(bond_touching), max_events=int(max_events),
                             progress_every=pol.PROGRESS_EVERY if bar.active else 0)
    if bond_touching:
        st[pol.CONTACTS], st[pol.ACTIVE_ROWS] = _bond_touching_rows(mesh, cs)
    starts = mesh.bundle_start[:-1]
    states = []
    ir = 0
    band = mesh.height * pol.BAND_FRACTION
    passes_at = 0
    sub = cr = scratch = None

    def refresh():
        """Gaps of every row from the deflections; candidate rows (gap ≤ band) and their nodes."""
        nonlocal cr, sub, scratch
        v = _deflection(mesh, cs, gs, ei, cs.active_rows(), lam, modes)
        cand, cal, cpos, nodes, node_map = npath.candidates(cs.MT, mesh.con_g0, v, fs[npath.TAU], cs.is_active,
                                                            frozen, band, cs.in_set)
        cr = npath.CandRows(cand, cpos, *cal)
        sub = npath.NodeSubset(nodes, node_map, cs.sub_base(nodes), mesh.node_s[nodes], mesh.node_bundle[nodes],
                               node_map[starts], np.searchsorted(mesh.node_bundle[nodes], np.arange(nb + 1)))
        scratch = npath.Scratch(np.empty(nodes.size), np.empty(nodes.size), np.empty(nc), cs.pos)
        fs[npath.BUDGET] = band

    refresh()
    after_singular = False
    while True:
        code = npath.run(cs.MT, cs.BT, cs.DT, cr, sub, scratch, path, opts, rec_tau[ir])
        n_ev = int(st[pol.EVENTS])
        if code == npath.SINGULAR and not after_singular:
            # a border row on a cluster the base holds in place: rebuild the base from the current
            # active set (it anchors or holds every cluster) and solve that
            after_singular = True
            code = npath.REFACTOR
        elif code == npath.SINGULAR:
            raise ConvergenceError("shear network: singular system (a cluster of bundles held by no platen)")
        else:
            after_singular = False
        if code == npath.RECORD:
            states.append(_state(mesh, model, cs, gs, ei, fs[npath.TAU], cs.active_rows(), lam, modes))
            ir += 1
            if ir == len(rec_tau):
                break
        elif code == npath.PASS:
            # the step may pass an excluded row: refresh every gap from the deflections, new band
            band = pol.next_band(band, n_ev - passes_at, cr.row.size)
            passes_at = n_ev
            refresh()
        elif code == npath.REFACTOR:
            cs.refactor()
            st[pol.STALE] = 0
            sub = sub._replace(base=cs.sub_base(sub.nodes))
        elif code == npath.EVFULL:
            path = path._replace(ev=np.concatenate([path.ev, np.zeros_like(path.ev)]),
                                 ev_kind=np.concatenate([path.ev_kind, np.zeros_like(path.ev_kind)]))
        elif code == npath.PROGRESS:
            bar.update(float(mesh.phi(fs[npath.TAU])), n_ev, int(st[pol.ACTIVE_ROWS]))
        elif code == npath.NOEVENT:
            raise ConvergenceError("no further contact event and the target is not reached: the stack "
                                   "offers no resistance (check the stack)")
        elif code == npath.MAXEV:
            raise ConvergenceError(f"more than max_events = {max_events} events before phi_target; "
                                   f"reached phi = {float(mesh.phi(fs[npath.TAU])):.4g}")
        elif code == npath.CYCLE:
            raise ConvergenceError("the active-set path cycles at a degenerate point (zero steps)")
        else:
            raise ConvergenceError("shear network: the active rows do not form a forest (redundant rows)")
    bar.close()
    n_ev = int(st[pol.EVENTS])
    ev, ev_kind = path.ev, path.ev_kind
    tau = ev[:n_ev, 0].copy()
    return CompactionResult(tau=tau, phi=mesh.phi(tau),
                            platen_force=ev[:n_ev, 1].copy(), active=ev[:n_ev, 2].astype(np.int64),
                            contacts=ev[:n_ev, 3].astype(np.int64), kind=ev_kind[:n_ev].copy(), states=states,
                            mesh=mesh, model=model, seconds=time.perf_counter() - t0,
                            refactorizations=cs.refactor_count, factor_seconds=cs.factor_seconds)


def _tolerances(mesh, cs):
    """Zero tests of the path: gap rates (~1), force rates (~GS/l or EI/l³) and platen steps."""
    return 1e-10, 1e-9 * float(np.median(1.0 / cs.sigma)), 1e-14 * mesh.height


def _bond_touching_rows(mesh, cs):
    """The listing's start: every touching row active, the base refactorised; (contacts, rows)."""
    touching = np.flatnonzero(mesh.con_g0 <= 0.0)
    for c in touching:
        cs.activate(c)
    cs.refactor()
    return int(np.sum(mesh.con_kind[touching] == CONTACT)), int(touching.size)


class _PhiBar:
    """The tqdm bar over φ of a run (does nothing without ``progress``)."""

    def __init__(self, progress, phi0, phi_target, kind):
        self.phi0, self.bar = phi0, None
        if progress:
            from tqdm import tqdm
            self.bar = tqdm(total=round(100 * (phi_target - phi0), 2), unit="%φ", desc=f"compact {kind}")

    @property
    def active(self) -> bool:
        return self.bar is not None

    def update(self, phi, events, active_rows):
        if self.bar is not None:
            self.bar.n = round(100 * (phi - self.phi0), 2)
            self.bar.set_postfix(events=events, active=active_rows, refresh=False)
            self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.bar.n = self.bar.total
            self.bar.close()


def _deflection(mesh, cs, gs, ei, act, lam, modes):
    """Node deflections V = G Cᵀλ + N a (linear in the current forces and rigid-mode amplitudes)."""
    F = kr.scatter_forces(act, lam, mesh.con_node, mesh.con_coef, mesh.n_nodes)
    return kr.node_rates(F, mesh.bundle_start, mesh.node_s, gs, ei, modes, cs.blen, np.zeros(mesh.n_nodes))


def _state(mesh, model, cs, gs, ei, tau, act, lam, modes) -> CompactionState:
    f = np.zeros(mesh.n_constraints)
    f[act] = lam[act]
    v = _deflection(mesh, cs, gs, ei, act, f, modes)
    rot = None
    if model.kind != "shear":
        F = kr.scatter_forces(act, f, mesh.con_node, mesh.con_coef, mesh.n_nodes)
        rot = kr.node_rotations(F, mesh.bundle_start, mesh.node_s, ei, modes, cs.blen, np.zeros(mesh.n_nodes))
    return CompactionState(phi=float(mesh.phi(tau)), tau=float(tau), deflection=v, rotation=rot,
                           force=f, gap=mesh.gaps(v, tau), mesh=mesh)
