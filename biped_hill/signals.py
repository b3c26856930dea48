"""The package's signal handling, in one place.

A command or a sweep stops on SIGTERM as on Ctrl-C (:func:`sigterm_as_interrupt`), so that
its ``finally`` blocks run: temporary files are removed, checkpoints kept, worker processes
ended. Worker processes leave the decision to their parent (:func:`worker_signals`).
"""

from __future__ import annotations

import contextlib
import signal
import threading


@contextlib.contextmanager
def sigterm_as_interrupt(*others: int):
    """Within the block, SIGTERM (and the signals ``others``, e.g. SIGINT) raise KeyboardInterrupt
    like Ctrl-C; the previous handlers are restored after it.

    Yields the list of those signals received, for code that must know of an interrupt that
    something inside the block swallowed. Outside the main thread (where no handler can be
    set) it changes nothing and yields an empty list.
    """
    received: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return

    def interrupt(signum, frame):
        received.append(signum)
        raise KeyboardInterrupt

    previous = {}
    try:
        for signum in (signal.SIGTERM, *others):
            previous[signum] = signal.signal(signum, interrupt)
        yield received
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def worker_signals() -> None:
    """In a worker process: ignore Ctrl-C (the parent decides what an interrupt does) and end
    on SIGTERM (how the parent stops its workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def ignore_interrupts() -> None:
    """Ignore Ctrl-C and SIGTERM from now on (a command whose outcome is decided)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
