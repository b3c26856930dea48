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
        self.value = value
        self.requirement = requirement
        super().__init__(f"{name} = {shown if shown is not None else repr(value)}: {requirement}")


class ModelError(BipedHillError):
    """A robot model (URDF) is missing a part the package needs, or is malformed."""


class PlanError(BipedHillError):
    """The gait cannot be planned with these parameters (e.g. the leg cannot reach)."""


class OutputError(BipedHillError):
    """An output path cannot be written (not a regular file, missing folder, full disk, ...)."""


class CheckpointError(BipedHillError):
    """A sweep's checkpoint folder is damaged or belongs to another sweep."""
