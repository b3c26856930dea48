"""What the commands share to show their work: messages, progress bars and figure files."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import BipedHillError


def _configure_logging(quiet: bool) -> None:
    """Messages of the library (the ``biped_hill`` loggers) to stdout, plain, unless --quiet."""
    import logging

    log = logging.getLogger("biped_hill")
    for h in [h for h in log.handlers if getattr(h, "_biped_hill_cli", False)]:
        log.removeHandler(h)
    handler = logging.StreamHandler(sys.stdout)
    handler.setFormatter(logging.Formatter("%(message)s"))
    handler._biped_hill_cli = True
    log.addHandler(handler)
    log.setLevel(logging.WARNING if quiet else logging.INFO)
    log.propagate = False
    if quiet:  # Dask's own messages too (its workers stopping after an interrupt log their lost
        # heartbeats as errors): read at its import, in this process and in the worker processes it
        # starts, which inherit the environment; the package's own errors still reach stderr
        os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "critical")
        logging.getLogger("distributed").setLevel(logging.CRITICAL)  # if it was imported already


def _gait_work(args) -> dict:
    """The gait options' parameter objects (cli.options._gait_inputs), once the memory of planning
    and scoring the gait at their ``--samples`` is checked to fit (ParameterError before any work)."""
    from ..limits import check_gait_memory
    from .options import _gait_inputs

    _check_params_speed(args)
    inputs = _gait_inputs(args)
    if getattr(args, "params", None):
        inputs = _params_inputs(args, inputs)
    check_gait_memory(inputs["sampling"].samples, 1, getattr(args, "arrangement", None) or "single")
    return inputs


def _check_params_speed(args) -> None:
    """Refuse --speed with --params: the file fixes the gait and so its speed (the file's xd0
    would win, while the run recorded the asked speed as ``asked_speed``)."""
    if getattr(args, "params", None) and getattr(args, "speed", None) is not None:
        raise BipedHillError(
            f"--speed {args.speed:g} cannot be combined with --params {args.params}: the file fixes the gait "
            "and its speed (give one of them)"
        )


def _params_inputs(args, inputs: dict) -> dict:
    """The gait's inputs from ``--params FILE`` (:func:`~biped_hill.runfile.read_params`; the options'
    where the file has none); the file's arrangement and sharing rule become the options', and a
    compare record (:func:`~biped_hill.runfile.is_compare_record`) is kept as ``args.compare_record``."""
    from ..paper import PAPER_ARRANGEMENT
    from ..runfile import GaitInputs, is_compare_record, read_params

    arrangement = getattr(args, "arrangement", None) or PAPER_ARRANGEMENT
    base = GaitInputs(**inputs, arrangement=arrangement, sharing=getattr(args, "sharing", None))
    found, obj = read_params(args.params, base)
    args.arrangement, args.sharing = found.arrangement, found.sharing
    args.compare_record = obj if is_compare_record(obj) else None
    out = found.run_kwargs()
    del out["arrangement"], out["sharing"]
    return out


def _progress(args):
    """Progress bars: never with --quiet, else only when stderr is a terminal."""
    return False if args.quiet else None


# the file endings matplotlib's Agg, PDF, SVG and PS backends write
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")


# the formats of --fig-format (a paper's: raster PNG, vector PDF and SVG)
FIGURE_FORMATS = ("png", "pdf", "svg")
DPI_RANGE = (10, 2400)


def _dpi(text: str) -> int:
    """--dpi: an integer in DPI_RANGE."""
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected an integer") from None
    if not DPI_RANGE[0] <= value <= DPI_RANGE[1]:
        raise argparse.ArgumentTypeError(f"{text!r}: must be between {DPI_RANGE[0]} and {DPI_RANGE[1]}")
    return value


def _add_figure_options(p, dpi: int, what: str) -> None:
    """--fig-format and --dpi; ``what`` says which figures they apply to."""
    g = p.add_argument_group("figures")
    g.add_argument(
        "--fig-format",
        choices=FIGURE_FORMATS,
        default=None,
        help=f"file format of {what}",
    )
    g.add_argument("--dpi", type=_dpi, default=dpi, help="resolution of raster figures (PNG), dots per inch")


def _check_plot(path, option: str, fig_format: str | None = None):
    """Check a figure path and that matplotlib is installed, before any work; None if no plot.

    With ``fig_format`` (--fig-format) the file name must end in it."""
    if not path:
        return None
    from ..files import check_output_file

    suffixes = FIGURE_SUFFIXES if fig_format is None else (f".{fig_format}",)
    if fig_format is not None and Path(path).suffix.lower() != suffixes[0]:
        raise BipedHillError(f"{option} {path}: the file name must end in {suffixes[0]} (--fig-format {fig_format})")
    target = check_output_file(path, option, suffixes)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise BipedHillError(f"{option} needs matplotlib: pip install 'biped_hill[plot]'") from None
    return target


def _save_figure(fig, path, dpi) -> None:
    from ..files import atomic_write

    fmt = Path(path).suffix.lower().lstrip(".")
    atomic_write(path, lambda p: fig.savefig(p, dpi=dpi, format=fmt))
