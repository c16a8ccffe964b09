"""The event policy of the exact path, written once for both event loops.

The contact-space loop (:func:`smcflow.compaction.solver._compact`, Python driving numba kernels)
and the spring-network loop (:func:`smcflow.compaction._network_path.run`, compiled) differ in
how they solve the rate problem, not in how they walk the path. What they share is here:

* the ratio test's order of events (:func:`smcflow.compaction._kernels.earlier`: the smaller
  platen step, at a tie the faster row, at zero steps the least row index, Murty's rule);
* the anti-cycling guard at degenerate points (:func:`degenerate_step`): a row toggled by zero
  steps ``TOGGLES_REFACTOR`` times forces a refactorisation (round-off of the updated factor), a
  row released ``TOGGLES_FREEZE`` times by zero steps is a touching, unloaded contact and may not
  close again before the platen moves; more than ``CYCLE_FACTOR`` × rows zero steps is a cycle;
* the candidate band (:func:`next_band`): only rows whose gap is below the band are scanned; a row
  outside cannot close before the platen has travelled band / (largest closing rate), which is
  tracked as a budget; the band adapts to how often the budget runs out;
* the rows the listing's rule bonds (gap ≤ ``TOUCH_GAP``).
"""
from __future__ import annotations

from numba import njit

#: the counters ``st`` of an event loop (int64 array): toggled rows, consecutive zero steps,
#: events, active contacts, active rows, refactorisation forced, border stale
N_TOGGLED, ZERO_STEPS, EVENTS, CONTACTS, ACTIVE_ROWS, FORCE_REFACTOR, STALE = range(7)
N_COUNTERS = 7

TOGGLES_REFACTOR = 3
TOGGLES_FREEZE = 6
CYCLE_FACTOR = 20
TOUCH_GAP = 1e-15
#: initial candidate band, as a fraction of the stack height
BAND_FRACTION = 1.0 / 16.0
#: the band doubles when its budget runs out within this many events, halves when it lasts longer
#: than BAND_SHRINK_EVENTS events over more than BAND_SHRINK_ROWS candidate rows
BAND_GROW_EVENTS, BAND_SHRINK_EVENTS, BAND_SHRINK_ROWS = 16, 64, 512
#: progress bar update, in events
PROGRESS_EVERY = 200


def next_band(band: float, events_since_pass: int, n_candidates: int) -> float:
    """The candidate band after its budget ran out ``events_since_pass`` events after the last time."""
    if events_since_pass < BAND_GROW_EVENTS:
        return 2.0 * band
    if events_since_pass > BAND_SHRINK_EVENTS and n_candidates > BAND_SHRINK_ROWS:
        return 0.5 * band
    return band


@njit(cache=True)
def degenerate_step(step, tiny, row, kind, st, toggled, toggle_cnt, frozen, cpos, flag):
    """Murty's rule at degenerate points and the anti-cycling guard, after the ratio test chose
    ``row`` (kind 1 closes, 2 releases) at platen step ``step``. Returns False on a cycle.

    A positive step ends the degenerate point: the frozen rows may close again (``flag``, aligned
    with the candidate rows by ``cpos``, goes back from 2 "frozen" to 0 "open"; empty ``flag``:
    none). A zero step counts the toggles of ``row``; sets ``st[FORCE_REFACTOR]``.
    """
    if step > tiny:
        st[ZERO_STEPS] = 0
        for i in range(st[N_TOGGLED]):
            r = toggled[i]
            frozen[r] = False
            toggle_cnt[r] = 0
            if flag.size and cpos[r] >= 0 and flag[cpos[r]] == 2:
                flag[cpos[r]] = 0
        st[N_TOGGLED] = 0
        return True
    st[ZERO_STEPS] += 1
    if toggle_cnt[row] == 0:
        toggled[st[N_TOGGLED]] = row
        st[N_TOGGLED] += 1
    toggle_cnt[row] += 1
    if toggle_cnt[row] == TOGGLES_REFACTOR:
        st[FORCE_REFACTOR] = 1          # round-off of the updated factorisation: refactorise first
    if toggle_cnt[row] >= TOGGLES_FREEZE and kind == 2:
        frozen[row] = True
    return st[ZERO_STEPS] <= CYCLE_FACTOR * toggle_cnt.size
