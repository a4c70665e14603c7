"""Structures 1a and 1b of Leszczyński and Pułaczewski (Fig. 1).

See :mod:`twostage.supervisor` for the overview.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v

__all__ = ["ParallelStructure", "GatedStructure", "StructureRecord"]

_COMBINE = ("weighted", "select")


@dataclass(frozen=True, eq=False)
class StructureRecord:
    """What a multi-stage structure did, sample by sample.

    Attributes
    ----------
    weights : ndarray, shape (n, k), or (n, B, k) in batch mode
        Gating signals o_n at each of the k calls (time on the last axis).
    outputs : ndarray, shape (n, k), or (n, B, k) in batch mode
        Each controller's output u_n, NaN where it was not computed (a
        controller with several outputs adds an axis before time).
    evaluations : ndarray of int, shape (n,)
        How many times each controller was computed; in batch mode, how many
        member-evaluations (one call on m members counts m).
    supervisor_evaluations : int
        How many times the supervisor was called (once per step, whatever B).
    """

    weights: np.ndarray
    outputs: np.ndarray
    evaluations: np.ndarray
    supervisor_evaluations: int

    @property
    def total_evaluations(self):
        """Controller evaluations summed over all controllers."""
        return int(self.evaluations.sum())


class _Structure:
    """Shared bookkeeping of structures 1a and 1b."""

    def __init__(self, controllers, supervisor, *, needs_time=False):
        controllers = list(controllers)
        if len(controllers) < 1:
            raise ValueError("controllers must hold at least one controller, got none")
        for i, c in enumerate(controllers):
            if not callable(c):
                raise TypeError(f"controllers[{i}] must be callable, got {type(c).__name__}")
        if not callable(supervisor):
            raise TypeError(f"supervisor must be callable (signals) -> weights, "
                            f"got {type(supervisor).__name__}")
        self.controllers = controllers
        self.supervisor = supervisor
        self.needs_time = bool(needs_time)
        self.reset()

    @property
    def n(self):
        """Number of controllers."""
        return len(self.controllers)

    def reset(self):
        """Clear the counters and history, and reset every part that can be reset."""
        for part in (*self.controllers, self.supervisor):
            if hasattr(part, "reset"):
                part.reset()
        self.evaluations = np.zeros(self.n, dtype=int)
        self.supervisor_evaluations = 0
        self._weights = []
        self._outputs = []

    def _weights_for(self, args):
        """Weights (n,) for one sample, or (n, B) for a batch of B members."""
        o = np.asarray(self.supervisor(*args), dtype=float)
        self.supervisor_evaluations += 1
        if o.ndim <= 1:
            o = o.reshape(-1)
            if o.size != self.n:
                raise ValueError(f"supervisor returned {o.size} weights for {self.n} controllers")
            # one sample, a few weights: checked in Python floats, cheaper than np.all's call
            if not all(0.0 <= x <= 1.0 for x in o.tolist()):
                raise ValueError(f"supervisor weights must lie in [0, 1], got {o!r}")
            return o
        elif o.ndim != 2 or o.shape[0] != self.n:
            raise ValueError(f"supervisor returned weights of shape {o.shape}: expected "
                             f"({self.n},) or ({self.n}, B) for {self.n} controllers")
        if not np.all((o >= 0) & (o <= 1)):
            raise ValueError(f"supervisor weights must lie in [0, 1], got {o!r}")
        return o

    def _evaluate(self, i, args, members=1):
        self.evaluations[i] += members
        return np.asarray(self.controllers[i](*args), dtype=float)

    def record(self):
        """Return a :class:`StructureRecord` of every call since the last reset.

        In batch mode the weights and outputs have shape (n, B, k): controller,
        member, call.
        """
        w = np.array(self._weights, dtype=float)
        out = np.array(self._outputs, dtype=float)
        if w.ndim == 3:                                   # batch: (k, n, B) -> (n, B, k)
            w, out = np.moveaxis(w, 0, -1), np.moveaxis(out, 0, -1)
        else:
            w = w.T.reshape(self.n, -1)
            out = out.T.reshape(self.n, -1) if out.ndim <= 2 else np.moveaxis(out, 0, -1)
        return StructureRecord(weights=w, outputs=out, evaluations=self.evaluations.copy(),
                               supervisor_evaluations=self.supervisor_evaluations)


def _gate(o, u):
    """Weights (B,) shaped to multiply outputs u of shape (B, ...)."""
    return o.reshape(o.shape + (1,) * (np.ndim(u) - 1))


class ParallelStructure(_Structure):
    """Structure 1a: every controller runs; the supervisor selects or weights.

    Parameters
    ----------
    controllers : sequence of callables
        S_1 ... S_n; each is called with the loop signals and returns u_n.
    supervisor : callable
        O: called with the same signals, returns the n weights o_n in [0, 1]
        (shape (n,)), or (n, B) for a batch of B members.
    combine : {"weighted", "select"}
        "weighted": u = sum_n o_n u_n. "select": u = u_m with m = argmax o_n
        (ties go to the lower index).
    needs_time : bool
        Set True to be called as ``(t, r, y)`` by the simulator.

    Notes
    -----
    Batch mode: when the supervisor returns (n, B) weights, every controller
    is called once with the full batched arguments and returns (B,) (or
    (B, m)) outputs; the combination is done member by member and
    ``evaluations`` grows by B per controller and call.

    References
    ----------
    .. [1] L. Leszczyński and J. Pułaczewski, "Dwuetapowe algorytmy sterowania" (two-stage
       control algorithms), Pomiary Automatyka Robotyka, Fig. 1a
       (:cite:`leszczynski2two`).

    Examples
    --------
    >>> from twostage.supervisor import CrispSwitch
    >>> s = ParallelStructure([lambda e: -1.0, lambda e: 2.0 * e],
    ...                       CrispSwitch(lambda e: abs(e), [0.5], order=(1, 0)))
    >>> float(s(0.2)), float(s(3.0))
    (0.4, -1.0)
    >>> s.evaluations.tolist()          # 1a computes both controllers every time
    [2, 2]
    >>> s(np.array([0.2, 3.0, -0.1])).tolist(), s.evaluations.tolist()     # a batch of 3
    ([0.4, -1.0, -0.2], [5, 5])
    """

    def __init__(self, controllers, supervisor, *, combine="weighted", needs_time=False):
        self.combine = v.choice(combine, "combine", _COMBINE)
        super().__init__(controllers, supervisor, needs_time=needs_time)

    def __call__(self, *args):
        o = self._weights_for(args)
        members = 1 if o.ndim == 1 else o.shape[1]
        outputs = [self._evaluate(i, args, members) for i in range(self.n)]   # all run, always
        if o.ndim == 1:
            if self.combine == "select":
                u = outputs[int(np.argmax(o))]
            else:
                u = sum(oi * ui for oi, ui in zip(o, outputs, strict=True))
        else:
            stacked = np.stack(_common_tail([_per_member(ui, members) for ui in outputs])[1])
            if self.combine == "select":
                u = stacked[np.argmax(o, axis=0), np.arange(members)]
            else:
                u = sum(_gate(oi, ui) * ui for oi, ui in zip(o, stacked, strict=True))
            outputs = stacked
        self._weights.append(o)
        self._outputs.append(np.array([np.asarray(x, dtype=float) for x in outputs]))
        return u


class GatedStructure(_Structure):
    """Structure 1b: controllers gated by o_n; a controller at o_n = 0 is not computed.

    The output is u = sum over {n : o_n > 0} of o_n u_n. The supervisor is
    computed first, and a controller whose gate is exactly zero is skipped
    altogether: it is not called, so its internal state (an integrator, a
    filter) does not advance while it is off. Design controllers for that
    (bumpless transfer) or keep them stateless.

    Parameters
    ----------
    controllers, supervisor, needs_time
        As for :class:`ParallelStructure`.

    Notes
    -----
    Batch mode: when the supervisor returns (n, B) weights, controller n is
    called only for the members whose gate o_n is positive, with every
    argument whose leading axis has length B sliced to those members (other
    arguments, e.g. the time t, are passed unchanged; when all B members are
    on, the arguments are passed as they are). Such a controller must
    therefore be stateless, or accept a varying subset of members (a
    per-member state indexed by the slice is the caller's business).
    ``evaluations[n]`` counts member-evaluations exactly: the number of
    (member, call) pairs at which S_n was computed.

    References
    ----------
    .. [1] L. Leszczyński and J. Pułaczewski, "Dwuetapowe algorytmy sterowania" (two-stage
       control algorithms), Pomiary Automatyka Robotyka, Fig. 1b
       (:cite:`leszczynski2two`).

    Examples
    --------
    >>> from twostage.supervisor import CrispSwitch
    >>> s = GatedStructure([lambda e: -1.0, lambda e: 2.0 * e],
    ...                    CrispSwitch(lambda e: abs(e), [0.5], order=(1, 0)))
    >>> float(s(0.2)), float(s(3.0))
    (0.4, -1.0)
    >>> s.evaluations.tolist()          # 1b computed each controller only once
    [1, 1]
    >>> s(np.array([0.2, 3.0, -0.1])).tolist(), s.evaluations.tolist()    # 2 + 1 members
    ([0.4, -1.0, -0.2], [2, 3])
    """

    def __call__(self, *args):
        o = self._weights_for(args)
        if o.ndim == 2:
            return self._call_batch(o, args)
        u = 0.0
        row = []
        for i, oi in enumerate(o.tolist()):      # floats: o's values, cheaper to index
            if oi == 0.0:                         # switched off: no computation at all
                row.append(math.nan)
                continue
            ui = self._evaluate(i, args)
            u = u + oi * ui
            row.append(ui)
        self._weights.append(o)
        self._outputs.append(np.array(row, dtype=float))
        return u

    def _call_batch(self, o, args):
        B = o.shape[1]
        computed = []
        for i in range(self.n):
            on = np.flatnonzero(o[i] > 0)
            if on.size == 0:                      # off for every member: not called
                continue
            sliced = args if on.size == B else tuple(
                np.asarray(a)[on] if np.ndim(a) >= 1 and np.shape(a)[0] == B else a
                for a in args)
            computed.append((i, on, _per_member(self._evaluate(i, sliced, on.size), on.size)))
        tail, parts = _common_tail([ui for _, _, ui in computed])
        computed = [(i, on, ui) for (i, on, _), ui in zip(computed, parts, strict=True)]
        u = np.zeros((B, *tail))
        rows = np.full((self.n, B, *tail), np.nan)
        for i, on, ui in computed:
            rows[i, on] = ui
            u[on] += _gate(o[i, on], ui) * ui
        self._weights.append(o)
        self._outputs.append(rows)
        return u


def _per_member(u, m):
    """Controller output as an (m, ...) array: a scalar (or unbatched) output is broadcast."""
    if u.ndim == 0 or u.shape[0] != m:
        u = np.broadcast_to(u, (m, *u.shape))
    return u


def _common_tail(outputs):
    """Per-member outputs (m_i, ...) brought to one trailing shape (a (m,) output spreads)."""
    tail = max((u.shape[1:] for u in outputs), key=len, default=())
    return tail, [np.broadcast_to(u.reshape(u.shape + (1,) * (len(tail) + 1 - u.ndim)),
                                  (u.shape[0], *tail)) for u in outputs]

