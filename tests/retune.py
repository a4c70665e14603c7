"""Re-tuning tests two at a time: the shipped tunings re-derived on both cores.

CI runs pytest serially, so one of the machine's two cores idles while a test re-tunes.
Each tuning is independent and seeded (differential evolution with the chapter's fixed
seed and budget; every evaluation deterministic), so running two at a time in worker
processes gives the same results as one after another, in about half the wall time.
The workers are module-level functions (a process pool pickles what it calls) and
return plain data.
"""

from __future__ import annotations

import importlib
from concurrent.futures import ProcessPoolExecutor

from twostage import _shipped as shipped
from twostage import contest as ct
from twostage.servo import equal as servo_equal
from twostage.windup import equal as windup_equal

#: worker processes: the CI machine's two cores
WORKERS = 2


def two_at_a_time(worker, items):
    """``[worker(item) for item in items]``, computed in :data:`WORKERS` processes."""
    with ProcessPoolExecutor(max_workers=WORKERS) as pool:
        return list(pool.map(worker, items))


def _change_set(job):
    module, name = job
    rivals = importlib.import_module(module)
    return shipped.tune_all(rivals.comparison(), rivals.changes(), only=(name,))


def tune_changes(module, names):
    """``{key: TuneResult}`` of the named change sets of ``module`` (e.g.
    ``"twostage.truck.rivals"``), as ``twostage._shipped.tune_all(..., only=names)``."""
    found = {}
    for part in two_at_a_time(_change_set, [(module, n) for n in names]):
        found.update(part)
    return found


def servo_candidate(name):
    """(budget, params) of the servo candidate `name` re-tuned (``servo.equal.tune_all``)."""
    r = servo_equal.tune_all([name])[name]
    return r.budget, r.params


def windup_set(set_name):
    """``{candidate: params}`` of windup's comparison `set_name`, every tunable one re-tuned."""
    cmp = windup_equal.comparison(set_name)
    return {c.name: ct.tune(c, cmp.problem, cmp.tasks.tuning, budget=windup_equal.BUDGET,
                            seed=windup_equal.SEED).params
            for c in cmp.candidates if len(c.space)}
