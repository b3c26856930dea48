"""Output files: checked before the work starts, written atomically, never over a special file.

Every file the package writes (sweep tables, checkpoints, figures, reports, HTML) goes
through :func:`atomic_write`: the content is written to a temporary name in the target's
folder (``.NAME.tmp-PID``) and renamed over the target, so a reader never sees half a
file. A target that exists and is not a regular file (a directory, a device such as
``/dev/full``, a FIFO, a socket) is refused; a symlink is written *through*: its regular
file target is replaced and the link is kept. Any ``OSError`` while writing (a full disk,
a read-only or pseudo file system) becomes one :class:`~biped_hill.errors.OutputError`
naming the path.

:func:`check_output_file` and :func:`check_output_dir` run the same checks up front, and
try to create a file in the folder, so that a command refuses an unusable path before it
computes anything.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

from .errors import OutputError, ParameterError

_TMP = re.compile(r"^\..+\.tmp-(\d+)(\.\w+)?$")  # .NAME.tmp-PID, or .STEM.tmp-PID.SUFFIX (keep_suffix)


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return 255


def tmp_name(target: Path, keep_suffix: bool = False) -> Path:
    """The temporary name of ``target`` for this process (shortened when it would be too long):
    ``.NAME.tmp-PID``, or ``.STEM.tmp-PID.SUFFIX`` with ``keep_suffix`` (for writers that pick
    the format from the file name's ending)."""
    ending = target.suffix if keep_suffix else ""
    suffix = f".tmp-{os.getpid()}{ending}"
    limit = _name_max(target.parent) if target.parent.is_dir() else 255
    name = target.name[: len(target.name) - len(ending)]
    while len(os.fsencode(f".{name}{suffix}")) > limit and name:
        name = name[:-1]
    return target.with_name(f".{name}{suffix}")


def _as_path(path, what: str) -> Path:
    if isinstance(path, bool) or not isinstance(path, str | os.PathLike) or str(path) == "":
        raise ParameterError(what, path, "must be a file path (str or os.PathLike)")
    p = Path(path)
    _check_name_lengths(p)
    return p


def _check_name_lengths(p: Path) -> None:
    """OutputError naming the first part of ``p`` (a folder's or the file's name) longer than
    its file system allows, or the whole path when longer than PATH_MAX (ENAMETOOLONG would
    otherwise surface from the first stat)."""
    try:
        path_max = int(os.pathconf("/", "PC_PATH_MAX"))
    except (OSError, ValueError):
        path_max = 4096
    if len(os.fsencode(os.path.abspath(p))) >= path_max:
        raise OutputError(f"{str(p)[:60]}...: path longer than {path_max - 1} bytes")
    folder = Path(p.anchor) if p.is_absolute() else Path(".")
    for part in p.parts[1:] if p.is_absolute() else p.parts:
        upto = folder / part
        limit = _name_max(_existing(folder))
        if len(os.fsencode(part)) > limit:
            kind = "file name" if upto == p else "folder name"
            raise OutputError(f"{upto}: {kind} longer than {limit} bytes")
        folder = upto


def _existing(folder: Path) -> Path:
    """``folder``, or its nearest ancestor that exists (whose file system a new name is on)."""
    while not folder.is_dir() and folder != folder.parent:
        folder = folder.parent
    return folder


def _strerror(exc: OSError) -> str:
    return exc.strerror or str(exc) or type(exc).__name__


def resolve_target(path, what: str = "path") -> Path:
    """The file that writing ``path`` replaces: a symlink's target, checked to be writable over.

    Raises
    ------
    OutputError
        When the path (or the symlink's target) exists and is not a regular file, or the
        symlink dangles.
    """
    p = _as_path(path, what)  # every name in the path within its file system's limit
    try:
        link = p.is_symlink()
    except OSError as exc:
        raise OutputError(f"{p}: cannot use as an output file ({_strerror(exc)})") from None
    if link:
        target = Path(os.path.realpath(p))
        if not target.exists():
            raise OutputError(f"{p}: a symlink to {target}, which does not exist; refusing to write through it")
        p = target
    try:
        mode = os.stat(p).st_mode
    except FileNotFoundError:
        return p
    except NotADirectoryError:
        raise OutputError(f"{p}: a part of the path is not a folder") from None
    except OSError as exc:
        raise OutputError(f"{p}: cannot use as an output file ({_strerror(exc)})") from None
    if not stat.S_ISREG(mode):
        kind = "a directory" if stat.S_ISDIR(mode) else "not a regular file (a device, FIFO or socket)"
        raise OutputError(f"{p}: exists and is {kind}; refusing to replace it")
    return p


def _probe(folder: Path, shown: Path) -> None:
    """Create and remove a file in ``folder``: the only sure test that writing there works."""
    probe = folder / f".biped-hill-probe-{os.getpid()}"
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        return
    except OSError as exc:
        raise OutputError(f"{shown}: cannot write in {folder} ({_strerror(exc)})") from None
    os.close(fd)
    try:
        os.unlink(probe)
    except OSError:
        pass


def check_output_file(path, what: str = "path", suffixes: tuple[str, ...] | None = None) -> Path:
    """Check, before any work, that ``path`` can be written; return the file that will be.

    Parameters
    ----------
    path : str or os.PathLike
    what : str
        The option or argument named in the message.
    suffixes : tuple of str, optional
        Accepted file name endings (e.g. ``(".png",)``), case-insensitive.
    """
    p = resolve_target(path, what)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise ParameterError(what, str(path), f"must end in {' or '.join(suffixes)}")
    folder = p.parent
    if not folder.exists():
        raise OutputError(f"{p}: folder {folder} does not exist")
    if not folder.is_dir():
        raise OutputError(f"{p}: {folder} is not a folder")
    _probe(folder, p)
    return p


def check_output_dir(path, what: str = "out") -> Path:
    """Create the folder ``path`` if missing and check that files can be written in it."""
    p = _as_path(path, what)
    if p.is_symlink() and not p.exists():
        raise OutputError(f"{what} {p}: a symlink to {os.path.realpath(p)}, which does not exist")
    if p.exists() and not p.is_dir():
        raise OutputError(f"{what} {p}: exists and is not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{what} {p}: cannot create the folder ({_strerror(exc)})") from None
    _probe(p, p)
    return p


def atomic_write(path, write, keep_suffix: bool = False) -> Path:
    """Write through a temporary file in the same folder, then rename it over ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The file to (re)place. A symlink is written through to its regular-file target.
    write : callable
        ``write(tmp_path)`` writes the whole content to ``tmp_path``.
    keep_suffix : bool
        The temporary name ends as ``path`` does (``.gait.tmp-PID.gif``), for writers that
        pick the format from it.

    Returns
    -------
    Path
        ``path`` as given.

    Raises
    ------
    OutputError
        The target is not a regular file, or writing failed (the message names the path;
        the old file, if any, is left as it was and no temporary remains).
    """
    shown = _as_path(path, "path")
    target = resolve_target(shown)
    tmp = tmp_name(target, keep_suffix)
    try:
        write(tmp)
        os.replace(tmp, target)
    except OSError as exc:
        raise OutputError(f"{target}: cannot write ({_strerror(exc)})") from None
    finally:
        try:
            if tmp.exists():
                tmp.unlink()
        except OSError:
            pass
    return shown


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_temporaries(folder) -> list[Path]:
    """Delete ``.NAME.tmp-PID`` files in ``folder`` left by processes that no longer run."""
    removed = []
    folder = Path(folder)
    if not folder.is_dir():
        return removed
    for p in folder.iterdir():
        m = _TMP.match(p.name)
        if m and int(m.group(1)) != os.getpid() and not _alive(int(m.group(1))) and p.is_file():
            try:
                p.unlink()
                removed.append(p)
            except OSError:
                pass
    return removed
