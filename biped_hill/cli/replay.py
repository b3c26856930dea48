"""``biped-hill replay``: the gait in a browser through Meshcat, or as an HTML, GIF or MP4 file."""

from __future__ import annotations

from .gait import _scored_gait
from .options import _add_arrangement_options, _add_gait_options, _add_tendon_option
from .output import _check_params_speed, _gait_work

# the subcommand as ``biped-hill --help`` lists it
NAME = "replay"
HELP = "play the gait in a browser through Meshcat, or export a self-contained HTML animation"
DESCRIPTION = "Play the gait in a browser (Meshcat server on 127.0.0.1), or write it as HTML with --html."


MAX_WAIT = 86400.0  # s: --wait longer than a day is a typo


def _check_outputs(args):
    """Check the requested file (or the Meshcat extra) before any work; the movie path or None."""
    from ..params import check_range
    from ..replay import _check_playback, _meshcat

    check_range("wait", args.wait, 0.0, MAX_WAIT, lo_open=False, hi_open=False, unit="s")
    _check_playback(args.playback, args.steps, "playback")  # named as the option, before the gait is computed
    movie = args.gif or args.mp4
    if movie:
        from ..replay import check_movie_path

        option = "--gif" if args.gif else "--mp4"
        check_movie_path(movie, option)  # before the work: suffix and ffmpeg
        from ..files import check_output_file

        check_output_file(movie, option)
    else:
        _meshcat()  # the optional extra, before any work
    if args.html:
        from ..files import check_output_file

        check_output_file(args.html, "--html")
    return movie


# --speed used to be the playback rate; it is the running speed now, as on every command
SPEED_NOTE = (
    "biped-hill replay: note: --speed is the average running speed in m/s (it sets xd0), as on every "
    "command; the playback rate is --playback"
)


def _running_gait(args) -> dict:
    """The gait options' inputs; --speed (the running speed) noted on stderr, and refused when
    unreachable with a hint naming --playback (never read as the old playback rate)."""
    import sys

    from ..errors import ParameterError

    if args.speed is None:
        return _gait_work(args)
    _check_params_speed(args)  # refused in one line, before the note
    print(SPEED_NOTE, file=sys.stderr)
    try:
        return _gait_work(args)
    except ParameterError as exc:
        if exc.name != "speed":
            raise
        raise ParameterError(
            "speed",
            exc.value,
            f"{exc.requirement} (--speed is the running speed; for a playback rate use --playback "
            f"{_playback_example(args.speed)})",
        ) from None


def _playback_example(value: float) -> str:
    """A playback rate to suggest for a --speed that was meant as one: the value when it is a
    valid rate, else 0.5."""
    from ..errors import ParameterError
    from ..replay import _check_playback

    try:
        _check_playback(value, 1)
    except ParameterError:
        return "0.5"
    return f"{value:g}"


def _cmd_replay(args) -> int:
    from ..model import load_robot
    from ..replay import export_html, replay

    movie = _check_outputs(args)
    inputs = _running_gait(args)
    robot = load_robot(args.urdf)
    result = _scored_gait(robot, args, inputs)
    if movie:
        from ..replay import export_movie

        path = export_movie(result, movie, robot=robot, speed=args.playback, steps=args.steps)
        print(f"stick-figure animation written to {path}")
        return 0
    if args.html:
        path = export_html(result, args.html, robot=robot, speed=args.playback, steps=args.steps, loop=True)
        print(f"self-contained animation written to {path}")
        return 0
    replay(result, robot=robot, speed=args.playback, loop=args.loop, steps=args.steps, wait_for_viewer=args.wait)
    return 0


def add_options(p) -> None:
    """The options of ``biped-hill replay``."""
    from ..params import WAIT_FOR_VIEWER  # one default for the library and the command

    _add_gait_options(p, free_torso=False)
    _add_arrangement_options(p)
    _add_tendon_option(p)
    p.add_argument(
        "--playback", type=float, default=1.0, help="playback rate (1 = real time; --speed is the running speed)"
    )
    p.add_argument("--loop", action="store_true", help="play until Ctrl-C")
    p.add_argument("--steps", type=int, default=1, help="consecutive steps, legs alternating")
    p.add_argument(
        "--wait",
        type=float,
        default=WAIT_FOR_VIEWER,
        metavar="S",
        help="seconds to wait for a browser to open the URL before playing (0: do not wait)",
    )
    out = p.add_mutually_exclusive_group()
    out.add_argument("--html", metavar="FILE", help="write a self-contained HTML animation instead of serving")
    out.add_argument("--gif", metavar="FILE", help="write the stick figure as an animated GIF instead of serving")
    out.add_argument("--mp4", metavar="FILE", help="write the stick figure as an MP4 video (needs ffmpeg)")
    p.set_defaults(func=_cmd_replay)
