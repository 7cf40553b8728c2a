"""The plans a process has made for its sweep runs, so that it plans each motion once.

A sweep's sampled values (masses, the disturbance, the gains) leave the planned motion as it
is, so every run of a sweep has the same reference. A task carries no plan (a paper-sized plan
is 17 MB pickled): the process that runs it plans the motion the first time it needs it and
keeps it, by the sweep's digest and the run's
:meth:`~cdrr_pin.scenario.config.Scenario.plan_key`, for the next runs it is given. The
digest covers the sweep's files (the base scenario and every file it reads: the URDF, the
cable set, each patient's cable set), so a worker that outlives one sweep does not give its
plan to another sweep whose files changed; the plan key covers what the planner reads (the
arm, the start, the trajectory, duration and step, the patient), so two base scenarios or two
patients never share one.

Planning is deterministic, so a worker's plan is the parent's bit for bit. Only the last
:data:`SIZE` plans are kept (a paper-sized one holds about 17 MB).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from cdrr_pin.planning import JointTrajectory
    from cdrr_pin.scenario.prepare import Plans

#: Plans kept per process (the least recently used goes first).
SIZE = 4

T = TypeVar("T")


class PlanCache:
    """The last ``size`` plans used in a process, by key; safe to share between threads.

    Args:
        size: How many plans to keep (>= 1).
    """

    def __init__(self, size: int = SIZE) -> None:
        self.size = max(1, int(size))
        self._plans: OrderedDict[Hashable, JointTrajectory] = OrderedDict()
        self._lock = threading.Lock()  # guards _plans
        self._planning = threading.Lock()  # one thread plans, the others wait for its plan

    def __len__(self) -> int:
        return len(self._plans)

    def __contains__(self, key: object) -> bool:
        return key in self._plans

    def clear(self) -> None:
        """Forget every plan."""
        with self._lock:
            self._plans.clear()

    def _get(self, key: Hashable) -> JointTrajectory | None:
        with self._lock:
            plan = self._plans.get(key)
            if plan is not None:
                self._plans.move_to_end(key)
            return plan

    def _put(self, key: Hashable, plan: JointTrajectory) -> None:
        with self._lock:
            self._plans[key] = plan
            self._plans.move_to_end(key)
            while len(self._plans) > self.size:
                self._plans.popitem(last=False)

    def use(self, key: Hashable, plan_key: tuple[Any, ...], make: Callable[[Plans], T]) -> T:
        """``make(plans)``, where ``plans`` holds the plan kept under ``key`` (under
        ``plan_key``, as :func:`~cdrr_pin.scenario.prepare.prepare` looks for it) or is empty.

        A plan that ``make`` adds to ``plans`` under ``plan_key`` is kept under ``key``, also
        when ``make`` raises after planning (a run refused by a later check, such as the loop's
        time-step check, does not make the next run plan again). A missing plan is made by one
        thread at a time, so the threads of one process plan it once.
        """
        plan = self._get(key)
        if plan is None:
            with self._planning:
                plan = self._get(key)  # another thread may have planned it meanwhile
                if plan is None:
                    plans: Plans = {}
                    try:
                        return make(plans)
                    finally:
                        if plan_key in plans:
                            self._put(key, plans[plan_key])
        return make({plan_key: plan})


PROCESS_PLANS = PlanCache()
"""The plans of this process's sweep runs (:func:`cdrr_pin.sweep.task.prepare_task`): one
per process, as numba's compiled kernels are."""
