"""Up-front bounds on the work a call may start: refuse, in one line, what would exhaust memory.

A run whose estimated peak memory exceeds :data:`MEMORY_FRACTION` of this machine's
physical memory is refused before it allocates anything, with the estimate in the message.
"""

from __future__ import annotations

import os

from .errors import ParameterError

MEMORY_FRACTION = 0.5  # of the physical memory a single run may plan to use
FALLBACK_MEMORY = 8 * 2**30  # bytes, when the system does not say


def physical_memory() -> int:
    """This machine's physical memory, bytes."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (OSError, ValueError, AttributeError):
        return FALLBACK_MEMORY


def memory_budget() -> int:
    """Bytes one run may plan to use."""
    return int(MEMORY_FRACTION * physical_memory())


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB"


def check_memory(name: str, value, n_bytes: float, what: str) -> None:
    """Refuse ``value`` of parameter ``name`` when the run would need more than the budget.

    Parameters
    ----------
    name : str
        The parameter named in the message.
    value : object
        Its value (shown in the message).
    n_bytes : float
        Estimated peak memory of the run, bytes.
    what : str
        How big the run would be, in the user's terms ("a grid of 1e16 gaits").
    """
    budget = memory_budget()
    if n_bytes > budget:
        raise ParameterError(
            name,
            value,
            f"{what} would need about {_gib(n_bytes)} of memory, more than the {_gib(budget)} "
            f"({MEMORY_FRACTION:.0%} of this machine's) a run may use",
        )
