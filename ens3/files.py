"""Writing files so that a reader, a crash or ``kill -9`` finds the old file or the new one, never a part; and
reading the JSON documents users write (networks, arenas), with one clear error for a file that is not one.

Every file ens3 writes (checkpoints, ``params.toml``, networks, exports, drawings, plots, videos) is written to a
temporary file beside its target, ``.NAME.PID.RANDOM.tmp``, fsynced and renamed over the target
(:func:`replacing`, :func:`write_text`, :func:`save_figure`). A process killed while writing leaves its temporary
file behind; :func:`remove_stale_temporaries` removes those whose process is no longer running (``ens3 resume``
does, in the run directory).
"""

from __future__ import annotations

import json
import os
import re
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

#: a temporary file of :func:`temporary_beside`: the target's name, the writer's PID, 8 hex digits, the suffix kept
_TEMPORARY = re.compile(r"\..+\.(?P<pid>\d+)\.[0-9a-f]{8}\.tmp(\.\w+)?")


def temporary_beside(path: Path, keep_suffix: bool = False) -> Path:
    """A fresh temporary path in ``path``'s folder (with ``path``'s suffix at its end when ``keep_suffix``, for
    writers that choose the format by it)."""
    suffix = path.suffix if keep_suffix else ""
    return path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp{suffix}")


def move_into_place(tmp: Path, path: Path) -> None:
    """fsync ``tmp``, rename it over ``path`` and fsync the folder, so that the new file survives a power cut."""
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    os.replace(tmp, path)
    _fsync_folder(path.parent)


@contextmanager
def replacing(path: str | os.PathLike[str], keep_suffix: bool = False) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s new contents to; it replaces ``path`` when the block ends
    without an error, and is removed (``path`` left as it was) when it ends with one. A system error (the disk
    full, no permission) comes out as an OSError naming ``path``, not the temporary file or nothing."""
    path = Path(path)
    tmp = temporary_beside(path, keep_suffix)
    try:
        yield tmp
        move_into_place(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.errno is not None:
            raise OSError(exc.errno, exc.strerror, str(path)) from exc
        raise


def read_json(path: str | os.PathLike[str], what: str, error: type[Exception]) -> Any:
    """The JSON document in the file ``path``; a file that is missing, unreadable, not UTF-8 or not JSON (nested
    too deeply, a number of thousands of digits) raises ``error`` naming the file and the ``what`` it should be."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{path}: no such {what}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read the {what} ({exc})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    except RecursionError:
        raise error(f"{path}: not valid JSON (nested too deeply)") from None
    except ValueError as exc:  # an integer of more than 4300 digits
        raise error(f"{path}: not valid JSON ({exc})") from None


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """Replace ``path`` by ``text`` (UTF-8, ``\\n`` line ends)."""
    with replacing(path) as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)


def save_figure(fig: Any, path: str | os.PathLike[str], **savefig: Any) -> None:
    """Replace ``path`` by the matplotlib figure ``fig`` (the format from ``path``'s suffix, as ``savefig``), then
    close ``fig``, whether the save worked or not (pyplot keeps every open figure until it is closed)."""
    import matplotlib.pyplot as plt

    try:
        with replacing(path, keep_suffix=True) as tmp:
            # the format named here: without a suffix matplotlib would go by the temporary file's ".tmp"
            fig.savefig(tmp, **{"format": Path(path).suffix[1:].lower() or plt.rcParams["savefig.format"], **savefig})
    finally:
        plt.close(fig)


def remove_stale_temporaries(folder: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary files in ``folder`` that processes no longer running left (killed while writing);
    returns them. Files of running processes, anything not named as :func:`temporary_beside` names, and files that
    cannot be removed (housekeeping never stops a run) stay."""
    if os.name != "posix":  # os.kill(pid, 0) asks whether a process exists only on POSIX
        return []
    removed = []
    for candidate in Path(folder).glob(".*.tmp*"):
        match = _TEMPORARY.fullmatch(candidate.name)
        if match and candidate.is_file() and not _running(int(match["pid"])):
            try:
                candidate.unlink()
            except OSError:
                continue
            removed.append(candidate)
    return removed


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError):  # no such process; a number no process can have
        return False
    except PermissionError:  # another user's
        pass
    return True


def _fsync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:  # e.g. Windows: folders cannot be opened; the rename is still atomic
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
