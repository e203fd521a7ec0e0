"""The scheduler of a sweep's passes: each pass is a generator of solve requests, and
:func:`drive` runs several at once on an executor, each receiving only its own results, so that
their order of completion changes nothing; :func:`together` runs several solve generators of
one pass in lock-step (their independent solves at once)."""

from __future__ import annotations

import concurrent.futures as futures
from typing import Callable, Generator

from awesopt.curve.execution import Request

#: A solve to make ahead: (its key in the run's solves, its request), or None (none, or no more).
Ahead = Callable[[], "tuple[tuple, Request] | None"]


def drive(passes: dict[str, Generator], submit: Callable[[Request], futures.Future],
          workers: int = 1, running: Callable[[], set] = set, ahead: Ahead | None = None,
          solves: dict | None = None, woken: Callable[[], None] | None = None
          ) -> dict[str, dict]:
    """Run the ``passes`` at once, each solve through ``submit``; their return values by name.

    A pass yields a list of solve requests (its independent solves, e.g. one per branch), or
    futures of solves already submitted (the search's, which two passes may wait for), and
    receives their results in the same order, once all are done.

    Parameters
    ----------
    workers : int
        The executor's workers.
    running : callable
        The futures of other solves in flight (the search's cold starts): the driver wakes when
        each ends, waited for by a pass or not, so that ``woken`` stores it then and ``ahead``
        fills the worker it frees.
    ahead : callable, optional
        Where a worker would idle (the passes' solves and those of ``running`` fewer than
        ``workers``), names a solve to make ahead (:data:`Ahead`); its future joins
        ``solves`` under its key, where a pass's step takes it as the very solve it asks for.
    woken : callable, optional
        Called each time a solve has ended (the search's starts that have ended are then taken
        and stored: :meth:`~awesopt.curve.search.FamilySearch.collect`).
    """
    results: dict[str, dict] = {}
    flight: dict[futures.Future, list[tuple[str, int]]] = {}
    waiting: dict[str, list] = {}
    made: set[futures.Future] = set()
    noticed: set[futures.Future] = set()       # of ``running``, those seen to have ended

    def top_up():
        while ahead is not None and workers > 1:
            busy = {f for f in running() if not f.done()}
            if len(busy | made | set(flight)) >= workers:
                return
            next_solve = ahead()
            if next_solve is None:
                return
            key, request = next_solve
            solves[key] = future = submit(request)
            made.add(future)

    def advance(name, value):
        try:
            requests = passes[name].send(value)
        except StopIteration as stop:
            results[name] = stop.value
            return
        waiting[name] = [None] * len(requests)
        for i, request in enumerate(requests):
            future = request if isinstance(request, futures.Future) else submit(request)
            flight.setdefault(future, []).append((name, i))

    for name in passes:
        advance(name, None)
    top_up()
    while flight:
        loose = set(running()) - noticed
        done, _ = futures.wait({*flight, *made, *loose}, return_when=futures.FIRST_COMPLETED)
        made -= done
        noticed |= done & loose
        if woken is not None:
            woken()
        ready = sorted(((slot, future) for future in done if future in flight
                        for slot in flight.pop(future)), key=lambda entry: entry[0])
        for (name, i), future in ready:
            waiting[name][i] = future.result()
            if all(r is not None for r in waiting[name]):
                advance(name, waiting.pop(name))
        top_up()
    return results


def together(steps: list[Generator]):
    """Drive several solve generators (each yielding one request at a time) in lock-step: yield
    the list of their pending requests, send each its result; return their return values in
    order. Independent solves then run at once on the executor."""
    values: list = [None] * len(steps)
    pending: dict[int, Request] = {}
    for i, step in enumerate(steps):
        try:
            pending[i] = next(step)
        except StopIteration as stop:
            values[i] = stop.value
    while pending:
        order = sorted(pending)
        answers = yield [pending[i] for i in order]
        pending = {}
        for i, answer in zip(order, answers):
            try:
                pending[i] = steps[i].send(answer)
            except StopIteration as stop:
                values[i] = stop.value
    return values
