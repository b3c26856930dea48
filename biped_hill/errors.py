"""The package's exception types.

Every error raised on bad input is a :class:`BipedHillError`, itself a ``ValueError``, and
its message is one line that names the offending parameter (or file) and its value.
"""


class BipedHillError(ValueError):
    """Base class of every error the package raises on bad input or an impossible gait."""


class ParameterError(BipedHillError):
    """A parameter is not finite or lies outside its physical range."""

    def __init__(self, name: str, value, requirement: str, shown: str | None = None):
        self.name = name
        """The parameter's name (an argument, a field or a command-line option)."""
        self.value = value
        """The value given."""
        self.requirement = requirement
        """What the value must be."""
        self.shown = shown
        """The value as the message shows it (None: its repr)."""
        super().__init__(f"{name} = {shown if shown is not None else repr(value)}: {requirement}")


class ModelError(BipedHillError):
    """A robot model (URDF) is missing a part the package needs, or is malformed."""


class PlanError(BipedHillError):
    """The gait cannot be planned with these parameters (e.g. the leg cannot reach)."""


class OutputError(BipedHillError):
    """An output path cannot be written (not a regular file, missing folder, full disk, ...)."""


class CheckpointError(BipedHillError):
    """A sweep's checkpoint folder is damaged or belongs to another sweep."""


class SweepIncomplete(BipedHillError):
    """A sweep stopped before every gait was computed (interrupt or a dead worker).

    Every finished gait is kept in the checkpoint folder; ``resume_sweep`` finishes it.

    Attributes
    ----------
    done, total : int
        Gaits kept in ``folder`` and gaits of the sweep.
    folder : path or None
        The checkpoint folder (None: the sweep had none, nothing is kept).
    interrupted : bool
        True when the user stopped it (Ctrl-C, SIGTERM), False when it failed (a worker died
        or was stopped); the CLI exits with 130 or 1.
    """

    done: int
    total: int
    folder: object
    interrupted: bool

    def __init__(self, message: str, done: int, total: int, folder, interrupted: bool = False):
        super().__init__(message)
        self.done, self.total, self.folder = done, total, folder
        self.interrupted = bool(interrupted)


def error_line(exc: BaseException) -> str:
    """The first line of an error's message; prefixed with its type unless it is the package's own."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return text if isinstance(exc, BipedHillError) else f"{type(exc).__name__}: {text}"
