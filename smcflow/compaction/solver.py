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

Both loops (contact space: :class:`_ContactPath`, Python driving compiled kernels; spring network:
:class:`_NetworkPath` driving :mod:`smcflow.compaction._network_path`) walk the path with one event
policy, written once and compiled: :mod:`smcflow.compaction._policy`.

Degenerate points (several rows touching without load) are resolved by Murty's least-index rule;
a row toggled repeatedly by zero steps triggers a refactorisation (round-off of the updated
factorisation), and, as a last resort, is held open until the platen moves.

Known limit: the pure Euler–Bernoulli model ("bending") is ill-conditioned on real stacks (nodes
microns apart make elements of stiffness EI/l_e³ ~ 1e12 × the bundle's): use Timoshenko with a
small Ψ, as the thesis does for its bending series (Fig. 3.19).
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from smcflow.compaction import _kernels as kr
from smcflow.compaction import _network_path as npath
from smcflow.compaction import _policy as pol
from smcflow.compaction._contact_space import ContactSpace
from smcflow.compaction._network import ShearNetwork, net_mesh
from smcflow.compaction.beam import BeamModel
from smcflow.compaction.mesh import CONTACT, TOP, ContactMesh, build_mesh, checked_stack, stack_digest
from smcflow.errors import ConvergenceError, InputError
from smcflow.mesostructure.stack import Stack
from smcflow.quantities import integer
from smcflow.terminal import stderr_is_terminal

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
        was made with ``rule="listing"``).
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

    def _replace_time(self, seconds: float) -> "CompactionResult":
        """This result with the solver's wall time (mesh included)."""
        return dataclasses.replace(self, seconds=seconds)

    @property
    def final(self) -> CompactionState:
        return self.states[-1]

    @property
    def events(self) -> int:
        return int(self.tau.size)

    @property
    def releases(self) -> int:
        return int(np.sum(self.kind == 2))


#: the rules of the path: the exact one (a contact whose force would turn tensile is released, a
#: row enters the active set when it is pressed) and the thesis listing's (every touching row is
#: active, at the start and after each event, and contacts never open: forces may become tensile)
RULES = ("exact", "listing")



def compact(stack: Stack, model: BeamModel, phi_target: float, *, record_phi=(), mesh: ContactMesh | None = None,
            rule: str = "exact", progress: bool = False, network: bool | None = None, max_events: int | None = None,
            refactor_every: int | None = None) -> CompactionResult:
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
        Volume fractions, from the bulky one to ``phi_target``, at which the full state is stored:
        ``states`` holds one per distinct value in increasing order, then the final one.
    mesh : ContactMesh, optional
        A mesh already built from ``stack`` (default ``build_mesh(stack)``: the bulky state, platen
        on the highest bundles; ``build_mesh(stack, top_clearance)`` starts with a gap over it).
    rule : {"exact", "listing"}
        ``"exact"``: release a contact whose force would turn tensile (the exact path).
        ``"listing"``: the thesis listing's rule, every touching row active (at the start and after
        each event) and never released (forces may become tensile).
    progress : bool
        Show a tqdm bar over φ.
    network : bool, optional
        Shear model only: solve the rate problem as a spring network with an updated sparse
        Cholesky factorisation (:mod:`smcflow.compaction._network`, the default) rather than in
        contact space (``False``; both give the same path).
    max_events : int, optional
        Stop with :class:`ConvergenceError` beyond this number of events (≥ 1; default 50 per
        constraint row, plus 1000).
    refactor_every : int, optional
        Largest border of the updated factorisation before refactorising (≥ 1; shear model on 600
        bundles: 128 on the spring network, 96 in contact space, growing as the square root of the
        stack; 32 for Timoshenko: on its 600-bundle stack 64 lets the forces drift by 1e-9 relative
        and the gaps by 1e-10 m; 16 for bending, whose operator is the least well conditioned: with
        32 its path took 16 % more events and gained nothing). The beams also refactorise where
        the iterative refinement of their rates corrects them by more than :data:`REFINE_TOL`.

    Returns
    -------
    CompactionResult
    """
    # the dense border solves are small: threaded BLAS only spins (badly so on a loaded machine)
    from threadpoolctl import threadpool_limits
    t0 = time.perf_counter()
    run = _prepare(stack, model, phi_target, record_phi, mesh, rule, network, max_events, refactor_every)
    with threadpool_limits(limits=1, user_api="blas"):
        bar = _PhiBar(progress, run.phi0, run.phi_target, model.kind)
        if run.network:
            res = _NetworkPath(run, ShearNetwork(run.mesh, run.gs, capacity=run.refactor_every + 32), bar).walk()
        else:
            res = _ContactPath(run, ContactSpace(run.mesh, run.gs, run.ei, model.rigid_modes), bar).walk()
        bar.close()
    return res._replace_time(time.perf_counter() - t0)


@dataclass(frozen=True)
class _Run:
    """A checked compaction run: its mesh, model, targets and options."""
    mesh: ContactMesh
    model: BeamModel
    gs: np.ndarray
    ei: np.ndarray
    phi0: float
    phi_target: float
    rec_tau: tuple
    rule: str
    network: bool
    max_events: int
    refactor_every: int


#: beams: the largest relative correction (max norm) of the rates by iterative refinement that the
#: updated factorisation is trusted with; beyond it the operator is refactorised. On 150 Timoshenko
#: bundles (seed 3, elliptic sections) the gaps of loaded contacts then stay at −9e-14 m instead of
#: −4.5e-9 m (1e-2: −2.4e-11 m); on the 600-bundle benchmark (Ψ = 0.3) the path refactorises 241
#: times with 1e-3 (243 without the rule) and 1512 times with 1e-6 (40.2 s against 31.4 s)
REFINE_TOL = 1e-3


def _prepare(stack, model, phi_target, record_phi, mesh, rule, network, max_events, refactor_every) -> _Run:
    """Check the input of :func:`compact` and fill in its defaults."""
    if not isinstance(model, BeamModel):
        raise InputError(f"model: expected a BeamModel, got {type(model).__name__}")
    if rule not in RULES:
        raise InputError(f"rule: expected one of {RULES}, got {rule!r}")
    checked_stack(stack)
    if mesh is None:
        mesh = build_mesh(stack)
    elif not isinstance(mesh, ContactMesh):
        raise InputError(f"mesh: expected a ContactMesh (build_mesh(stack)), got {type(mesh).__name__}")
    elif mesh.stack_digest and mesh.stack_digest != stack_digest(stack):
        raise InputError(f"mesh: built from another stack than this one ({mesh.n_bundles} bundles, against "
                         f"{stack.n}; or the same number of bundles placed otherwise); give build_mesh(stack), "
                         f"or leave mesh out")
    phi0 = float(mesh.phi(0.0))
    phi_target = _checked_target(mesh, phi_target, phi0)
    rec = sorted(set(_checked_records(record_phi, phi0, phi_target)) - {phi_target}) + [phi_target]
    rec_tau = [float(mesh.tau(p)) for p in rec]
    rec_tau[0] = max(rec_tau[0], 0.0)
    gs, ei = model.rigidities(stack.width, stack.thickness)
    if network is None:
        network = model.kind == "shear"
    if network and model.kind != "shear":
        raise InputError(f"network: the spring-network solver is for the shear model, got {model.kind!r}")
    if refactor_every is None:
        # the refactorisation grows faster with the stack than the border's running cost
        refactor_every = (int((128 if network else 96) * max(1.0, np.sqrt(mesh.n_nodes / 6e4)))
                          if model.kind == "shear" else (32 if model.kind == "timoshenko" else 16))
    refactor_every = integer("refactor_every", refactor_every, 1)
    max_events = 50 * mesh.n_constraints + 1000 if max_events is None else integer("max_events", max_events, 1)
    return _Run(mesh, model, gs, ei, phi0, phi_target, tuple(rec_tau), rule, bool(network), int(max_events),
                int(refactor_every))


def _checked_records(record_phi, phi0, phi_target) -> list:
    """The volume fractions of ``record_phi``, each a number from the bulky one to the target."""
    try:
        values = [float(p) for p in np.atleast_1d(np.asarray(record_phi, dtype=object))]
    except (TypeError, ValueError):
        raise InputError(f"record_phi: expected a sequence of volume fractions, got {record_phi!r}") from None
    for p in values:
        if not phi0 <= p <= phi_target:
            raise InputError(f"record_phi: expected volume fractions from the bulky one ({phi0:.6g}) to "
                             f"phi_target ({phi_target:.6g}), got {p!r}")
    return values


def _checked_target(mesh, phi_target, phi0) -> float:
    try:
        phi_target = float(phi_target)
    except (TypeError, ValueError):
        raise InputError(f"phi_target: expected a volume fraction, got {phi_target!r}") from None
    if mesh.phi_solid <= phi0:
        raise InputError(f"phi_target: no volume fraction can be reached with this stack: the bulky stack "
                         f"(phi_initial = {phi0:.4g}, {1e3 * mesh.height:.4g} mm high) is already no higher than "
                         f"the thickness of two crossing bundles ({1e3 * mesh.height_solid:.4g} mm), so the "
                         f"platens cannot close on it (use more bundles or a smaller domain)")
    if not (phi0 < phi_target < 1.0):
        raise InputError(f"phi_target: expected a volume fraction above the bulky one of the stack "
                         f"(phi_initial = {phi0:.4g}) and below 1, got {phi_target!r}")
    if phi_target >= mesh.phi_solid:
        raise InputError(f"phi_target: {phi_target!r} cannot be reached with this stack: the platens would be "
                         f"{1e3 * float(mesh.height - mesh.tau(phi_target)):.4g} mm apart, less than the thickness of "
                         f"two crossing bundles ({1e3 * mesh.height_solid:.4g} mm); expected a volume fraction "
                         f"below {mesh.phi_solid:.4g} (use more bundles or a smaller domain)")
    return phi_target


def _rules(run, cs) -> pol.Rules:
    """The policy's constants for this run (zero tests: :func:`_tolerances`)."""
    tol_rate, tol_lam, tiny = _tolerances(run.mesh, cs)
    listing = run.rule == "listing"
    return pol.Rules(float(tol_rate), float(tol_lam), float(tiny), not listing, listing, run.model.kind == "shear")


_NO_EVENT = ("no further contact event and the target is not reached: the stack offers no resistance "
             "(check the stack)")
_CYCLE = "the active-set path cycles at a degenerate point (zero steps)"


def _max_events(run, phi):
    return ConvergenceError(f"more than max_events = {run.max_events} events before phi_target; reached phi = {phi:.4g}")


class _ContactPath:
    """The contact-space event loop: Python drives the solve (:class:`ContactSpace`) and the
    compiled kernels and event policy (:mod:`smcflow.compaction._policy`) over the candidate rows.

    Node subset. Shear model: the node rates are piecewise linear between loaded nodes, so they are
    only needed at the nodes of the candidate rows (which include the active ones) and the bundle
    starts (their rates are the translation rates that rebuild V from λ). Beams: every node (cubic
    pieces; the closing-rate bound is taken over every node).
    """

    def __init__(self, run, cs, bar):
        mesh = run.mesh
        nc, nb, nn = mesh.n_constraints, mesh.n_bundles, mesh.n_nodes
        self.run, self.cs, self.bar = run, cs, bar
        self.MT = net_mesh(mesh, run.gs)
        self.rules = _rules(run, cs)
        self.lam, self.lam_rate = np.zeros(nc), np.zeros(nc)
        self.modes, self.mode_rate = np.zeros((nb, 2)), np.zeros((nb, 2))
        self.act = np.zeros(0, np.int64)
        self.st, self.fs = np.zeros(pol.N_COUNTERS, np.int64), np.zeros(pol.N_FLOATS)
        self.guard = pol.Guard(np.zeros(nc, np.bool_), np.zeros(nc, np.int64), np.zeros(nc, np.int64))
        beams = run.model.kind != "shear"
        self.in_set = np.full(nn, beams, np.bool_)      # beams: every node in the subset
        self.refine = beams
        self.band = mesh.height * pol.BAND_FRACTION
        self.passes_at = 0
        self.events, self.kinds = [], []    # per event: its row of the table (EV_*) and its kind
        self.states = []
        if self.rules.bond_touching:
            self.st[pol.CONTACTS], self.st[pol.ACTIVE_ROWS] = _bond_touching_rows(mesh, cs)
        self.refresh()

    def refresh(self):
        """Gaps of every row from the deflections; candidate rows (gap ≤ band) and their nodes."""
        m = self.run.mesh
        self._sync_forces()
        v = _deflection(m, self.cs, self.run.gs, self.run.ei, self.act, self.lam, self.modes)
        self.cr, nodes, self.node_map = pol.candidates(self.MT, m.con_g0, v, self.fs[pol.TAU], self.cs.is_active,
                                                       self.guard.frozen, self.band, self.in_set)
        self.rs = pol.row_state(self.cr.row.size)
        on = self.cr.flag == pol.ACTIVE
        self.rs.lam[on] = self.lam[self.cr.row[on]]
        self.sub_start = np.searchsorted(m.node_bundle[nodes], np.arange(m.n_bundles + 1))
        self.sub_s = m.node_s[nodes]
        self.fs[pol.BUDGET] = self.band

    def _sync_forces(self):
        """The forces of the active rows back from the candidate arrays (the loop advances those)."""
        cr = getattr(self, "cr", None)
        if cr is not None:
            on = cr.flag == pol.ACTIVE
            self.lam[cr.row[on]] = self.rs.lam[on]

    def solve(self):
        """Force rates of the active rows and rigid-mode rates (refactorised when the border is full)."""
        cs, nc = self.cs, self.run.mesh.n_constraints
        if cs.border >= self.run.refactor_every or (self.st[pol.FORCE_REFACTOR] and cs.border):
            cs.refactor()
        self.st[pol.FORCE_REFACTOR] = 0
        keys, y = cs.solve()
        if self.refine:
            # the operator of beams with pivoting chains is ill-conditioned (regularised rotations):
            # one step of iterative refinement restores the exact rates; one that corrects them by
            # more than REFINE_TOL finds an updated factorisation that lost its accuracy (its rates
            # let loaded contacts drift into each other by nanometres): refactorise and solve again
            keys, y1 = cs.refine(keys, y, self._residual)
            if cs.border and y1.size and np.abs(y1 - y).max() > REFINE_TOL * np.abs(y1).max():
                cs.refactor()
                keys, y = cs.solve()
                keys, y1 = cs.refine(keys, y, self._residual)
            y = y1
        self.lam_rate[self.act] = 0.0
        ck = keys < nc
        self.act = keys[ck]
        self.lam_rate[self.act] = y[ck]
        self.mode_rate[:] = 0.0
        mb, mi = np.divmod(keys[~ck] - nc, 2)
        self.mode_rate[mb, mi] = y[~ck] * cs.sigma[mb]

    def rates(self):
        """Node rates on the subset; the candidate rows' force rates; the closing-rate bound."""
        m, run = self.run.mesh, self.run
        F = kr.scatter_forces_sub(self.act, self.lam_rate, m.con_node, m.con_coef, self.node_map, self.sub_s.size)
        du = kr.node_rates(F, self.sub_start, self.sub_s, run.gs, run.ei, self.mode_rate, self.cs.blen,
                           np.empty(self.sub_s.size))
        on = self.cr.flag == pol.ACTIVE
        self.rs.lam_rate[:] = 0.0
        self.rs.lam_rate[on] = self.lam_rate[self.cr.row[on]]
        self.fs[pol.BOUND] = pol.closing_bound(du, self.rules)
        return du

    def walk(self) -> CompactionResult:
        rec_tau, ir = self.run.rec_tau, 0
        while True:
            self.solve()
            du = self.rates()
            while True:
                step, row, kind = pol.ratio_test(self.cr, self.rs, du, self.rules)
                if pol.needs_refresh(step, rec_tau[ir], self.fs):
                    # the step may pass an excluded row: refresh every gap from the deflections, new band
                    self.band = pol.next_band(self.band, len(self.events) - self.passes_at, self.cr.row.size)
                    self.passes_at = len(self.events)
                    self.refresh()
                    du = self.rates()
                    continue
                d, stop = pol.advance_to(self.cr, self.rs, self.fs, step, rec_tau[ir])
                if d > 0:
                    self.modes += self.mode_rate * d
                if not stop:
                    break
                self._sync_forces()
                self.states.append(_state(self.run, self.cs, self.fs[pol.TAU], self.act, self.lam, self.modes))
                ir += 1
                if ir == len(rec_tau):
                    return self.result()
            if row < 0:
                raise ConvergenceError(_NO_EVENT)
            if not pol.degenerate_step(step, row, kind, self.st, self.guard, self.cr, self.rules.tiny):
                raise ConvergenceError(_CYCLE)
            self.event(row, kind)

    def event(self, row, kind):
        """Activate or release ``row`` (with the listing's bonding) and record the event."""
        cr, rs, st, cs = self.cr, self.rs, self.st, self.cs
        t = cr.pos[row]
        if kind == pol.CLOSES:
            pol.mark_active(cr, rs, t, st)
            cs.activate(row)
            if self.rules.bond_touching:  # the listing's rule: every touching row is active
                for tt in pol.touching_rows(cr):
                    pol.mark_active(cr, rs, tt, st)
                    cs.activate(cr.row[tt])
        else:
            pol.mark_released(cr, rs, t, st, self.guard)
            self.lam[row] = 0.0
            cs.deactivate(row)
        tau = float(self.fs[pol.TAU])
        row_ = np.empty(npath.N_EV_COLUMNS)
        row_[npath.EV_TAU], row_[npath.EV_FORCE] = tau, pol.top_sum(cr, rs.lam)
        row_[npath.EV_ROWS], row_[npath.EV_CONTACTS] = st[pol.ACTIVE_ROWS], st[pol.CONTACTS]
        self.events.append(row_)
        self.kinds.append(kind)
        n = len(self.events)
        if n > self.run.max_events:
            raise _max_events(self.run, float(self.run.mesh.phi(tau)))
        if n % pol.PROGRESS_EVERY == 0:
            self.bar.update(float(self.run.mesh.phi(tau)), n, int(st[pol.ACTIVE_ROWS]))

    def result(self) -> CompactionResult:
        ev = np.array(self.events, float).reshape(-1, npath.N_EV_COLUMNS)
        return _result(self.run, self.cs, ev, np.array(self.kinds, np.int8), self.states)

    def _residual(self, keys_, y_):
        """b − M y for the rate problem, from the beam responses (O(n))."""
        m, cs, run = self.run.mesh, self.cs, self.run
        nc, nb, nn = m.n_constraints, m.n_bundles, m.n_nodes
        lr = np.zeros(nc)
        ckk = keys_ < nc
        lr[keys_[ckk]] = y_[ckk]
        mr = np.zeros((nb, 2))
        b_, i_ = np.divmod(keys_[~ckk] - nc, 2)
        mr[b_, i_] = y_[~ckk] * cs.sigma[b_]
        a_ = keys_[ckk]
        Fr = kr.scatter_forces(a_, lr, m.con_node, m.con_coef, nn)
        dur = kr.node_rates(Fr, m.bundle_start, m.node_s, run.gs, run.ei, mr, cs.blen, np.zeros(nn))
        out = np.empty(keys_.size)
        n0_, n1_ = m.con_node[a_, 0], m.con_node[a_, 1]
        gr = m.con_rate[a_] + m.con_coef[a_, 0] * dur[n0_]
        m1 = n1_ >= 0
        gr[m1] += m.con_coef[a_[m1], 1] * dur[n1_[m1]]
        out[ckk] = -gr
        bstart = m.bundle_start[:-1]
        nonempty = m.bundle_start[1:] > bstart
        res0, res1 = np.zeros(nb), np.zeros(nb)
        res0[nonempty] = np.add.reduceat(Fr, bstart[nonempty])
        res1[nonempty] = np.add.reduceat(Fr * m.node_s, bstart[nonempty]) / cs.blen[nonempty]
        eta_sig = np.outer(cs.sigma, cs.eta)
        mode_res = (np.where(i_ == kr.TRANSLATION, res0[b_], res1[b_]) * cs.sigma[b_]
                    - eta_sig[b_, i_] * y_[~ckk])
        out[~ckk] = -mode_res
        return out


class _NetworkPath:
    """The shear path on the spring network: the compiled event loop (:mod:`._network_path`)
    driven from here for the candidate refresh, the refactorisations and the record points."""

    def __init__(self, run, cs, bar):
        mesh = run.mesh
        nc, nb = mesh.n_constraints, mesh.n_bundles
        self.run, self.cs, self.bar = run, cs, bar
        rules = _rules(run, cs)
        guard = pol.Guard(np.zeros(nc, np.bool_), np.zeros(nc, np.int64), np.zeros(nc, np.int64))
        self.path = npath.PathState(lam=np.zeros(nc), modes=np.zeros((nb, 2)), mode_rate=np.zeros(nb), guard=guard,
                                    st=np.zeros(pol.N_COUNTERS, np.int64), fs=np.zeros(pol.N_FLOATS),
                                    ev=np.zeros((4096, npath.N_EV_COLUMNS)), ev_kind=np.zeros(4096, np.int8))
        self.opts = npath.LoopOptions(kappa=float(cs.kappa), refactor_every=int(run.refactor_every), rules=rules,
                                      max_events=int(run.max_events),
                                      progress_every=pol.PROGRESS_EVERY if bar.active else 0)
        if rules.bond_touching:
            st = self.path.st
            st[pol.CONTACTS], st[pol.ACTIVE_ROWS] = _bond_touching_rows(mesh, cs)
        self.states = []
        self.band = mesh.height * pol.BAND_FRACTION
        self.passes_at = 0
        self.refresh()

    def refresh(self):
        """Gaps of every row from the deflections; candidate rows (gap ≤ band) and their nodes."""
        m, cs, path = self.run.mesh, self.cs, self.path
        nb = m.n_bundles
        v = _deflection(m, cs, self.run.gs, self.run.ei, cs.active_rows(), path.lam, path.modes)
        self.cr, nodes, node_map = pol.candidates(cs.MT, m.con_g0, v, path.fs[pol.TAU], cs.is_active,
                                                  path.guard.frozen, self.band, cs.in_set)
        self.sub = npath.NodeSubset(nodes, node_map, cs.sub_base(nodes), m.node_s[nodes], m.node_bundle[nodes],
                                    node_map[m.bundle_start[:-1]],
                                    np.searchsorted(m.node_bundle[nodes], np.arange(nb + 1)))
        self.scratch = npath.scratch(nodes.size, m.n_constraints, cs.pos)
        path.fs[pol.BUDGET] = self.band

    def walk(self) -> CompactionResult:
        run, cs = self.run, self.cs
        ir = 0
        after_singular = False
        while True:
            code = npath.run(cs.MT, cs.BT, cs.DT, self.cr, self.sub, self.scratch, self.path, self.opts,
                             run.rec_tau[ir])
            if code == npath.SINGULAR:
                if after_singular:
                    raise ConvergenceError("shear network: singular system (a cluster of bundles held by no platen)")
                # a border row on a cluster the base holds in place: rebuild the base from the current
                # active set (it anchors or holds every cluster) and solve that
                code = npath.REFACTOR
                after_singular = True
            else:
                after_singular = False
            if code == npath.RECORD:
                path = self.path
                self.states.append(_state(run, cs, path.fs[pol.TAU], cs.active_rows(), path.lam, path.modes))
                ir += 1
                if ir == len(run.rec_tau):
                    return self.result()
            else:
                self.handle(code)

    def handle(self, code):
        """What the compiled loop returned for, other than a record point."""
        path, st, run = self.path, self.path.st, self.run
        n_ev = int(st[pol.EVENTS])
        phi = float(run.mesh.phi(path.fs[pol.TAU]))
        if code == npath.PASS:
            # the step may pass an excluded row: refresh every gap from the deflections, new band
            self.band = pol.next_band(self.band, n_ev - self.passes_at, self.cr.row.size)
            self.passes_at = n_ev
            self.refresh()
        elif code == npath.REFACTOR:
            self.cs.refactor()
            st[pol.STALE] = 0
            self.sub = self.sub._replace(base=self.cs.sub_base(self.sub.nodes))
        elif code == npath.EVFULL:
            self.path = path._replace(ev=np.concatenate([path.ev, np.zeros_like(path.ev)]),
                                      ev_kind=np.concatenate([path.ev_kind, np.zeros_like(path.ev_kind)]))
        elif code == npath.PROGRESS:
            self.bar.update(phi, n_ev, int(st[pol.ACTIVE_ROWS]))
        elif code == npath.NOEVENT:
            raise ConvergenceError(_NO_EVENT)
        elif code == npath.MAXEV:
            raise _max_events(run, phi)
        elif code == npath.CYCLE:
            raise ConvergenceError(_CYCLE)
        else:
            raise ConvergenceError("shear network: the active rows do not form a forest (redundant rows)")

    def result(self) -> CompactionResult:
        n_ev = int(self.path.st[pol.EVENTS])
        return _result(self.run, self.cs, self.path.ev[:n_ev], self.path.ev_kind[:n_ev].copy(), self.states)


def _result(run, cs, ev, kind, states) -> CompactionResult:
    """The result from the event table ``ev`` (columns ``_network_path.EV_*``) and the states."""
    tau = ev[:, npath.EV_TAU].copy()
    return CompactionResult(tau=tau, phi=run.mesh.phi(tau), platen_force=ev[:, npath.EV_FORCE].copy(),
                            active=ev[:, npath.EV_ROWS].astype(np.int64),
                            contacts=ev[:, npath.EV_CONTACTS].astype(np.int64), kind=kind, states=states,
                            mesh=run.mesh, model=run.model, refactorizations=cs.refactor_count,
                            factor_seconds=cs.factor_seconds)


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
        if progress and stderr_is_terminal():   # off a terminal a bar would fill a log with carriage returns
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


def _state(run, cs, tau, act, lam, modes) -> CompactionState:
    """The equilibrium state at platen travel τ from the forces of the active rows and the modes."""
    mesh, model, gs, ei = run.mesh, run.model, run.gs, run.ei
    f = np.zeros(mesh.n_constraints)
    f[act] = lam[act]
    v = _deflection(mesh, cs, gs, ei, act, f, modes)
    rot = None
    if model.kind != "shear":
        F = kr.scatter_forces(act, f, mesh.con_node, mesh.con_coef, mesh.n_nodes)
        rot = kr.node_rotations(F, mesh.bundle_start, mesh.node_s, ei, modes, cs.blen, np.zeros(mesh.n_nodes))
    return CompactionState(phi=float(mesh.phi(tau)), tau=float(tau), deflection=v, rotation=rot,
                           force=f, gap=mesh.gaps(v, tau), mesh=mesh)
