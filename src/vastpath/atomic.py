"""Write files whole or not at all: to a temporary file beside the target, then rename.

JSON is written strictly (:func:`write_json`, :func:`json_text`): JSON has no NaN or Infinity,
so a non-finite float (a cost of ``inf`` from ``penalty = 1e308``, a NaN metric) is written as
``null``, never as the bare ``NaN`` / ``Infinity`` that Python's ``json`` emits by default and
that strict parsers reject. numpy scalars and arrays are written as numbers and lists.
"""

import contextlib
import errno
import json
import math
import os
import re
import stat
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

_UMASK = os.umask(0)
os.umask(_UMASK)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it is renamed onto ``path``.

    For writers that want a file name (``savefig``, ``to_netcdf``). On error the temporary
    file is removed and whatever was at ``path`` before is left untouched; a read-only file at
    ``path`` is not replaced (PermissionError), and an OSError names ``path``. The temporary's
    name holds the writer's process id, so that one left by a killed process can be told
    from one being written (:func:`remove_orphan_temporaries`).
    """
    target = Path(path)
    if target.is_file() and not _writable(target):
        raise PermissionError(errno.EACCES, "is read-only; not replaced", str(target))
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.{os.getpid()}.", suffix=target.suffix,
                                   dir=target.parent)  # fmt: skip
    except OSError as err:  # named after the target, not the temporary
        raise type(err)(err.errno, err.strerror, str(target)) from None
    os.close(fd)
    tmp_path = Path(tmp)
    os.chmod(tmp_path, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the usual permissions
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except OSError as err:
        if err.filename != str(tmp_path):
            raise
        raise type(err)(err.errno, err.strerror, str(target)) from None
    finally:
        tmp_path.unlink(missing_ok=True)


def _writable(path: Path) -> bool:
    """Whether the user may write ``path``: its owner's write bit (root too) and access."""
    return bool(path.stat().st_mode & stat.S_IWUSR) and os.access(path, os.W_OK)


def check_writable(folder: str | os.PathLike[str]) -> None:
    """Create ``folder`` and a file in it, so that an unwritable output folder is an OSError
    naming it before any long work."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as err:
        raise type(err)(err.errno, err.strerror, str(folder)) from None


_TEMPORARY = re.compile(r"\..+\.(?P<pid>\d+)\.[a-z0-9_]{8}(\.[^./]+)?")
"""The name of an :func:`atomic_path` temporary: ``.NAME.PID.XXXXXXXX.SUFFIX``."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_orphan_temporaries(folder: str | os.PathLike[str]) -> list[str]:
    """Remove the :func:`atomic_path` temporaries in ``folder`` whose writer is gone (a
    process killed before it could remove them); their names."""
    removed = []
    for p in Path(folder).glob(".*"):
        m = _TEMPORARY.fullmatch(p.name)
        if m and p.is_file() and not p.is_symlink() and not _alive(int(m["pid"])):
            p.unlink(missing_ok=True)
            removed.append(p.name)
    return sorted(removed)


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` to ``path`` atomically (UTF-8)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def finite_json(value: Any) -> Any:
    """``value`` with every non-finite float replaced by ``None`` and numpy types made plain."""
    if isinstance(value, bool | str | None):
        return value
    if isinstance(value, float | np.floating):
        f = float(value)
        return f if math.isfinite(f) else None
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.ndarray):
        return finite_json(value.tolist())
    if isinstance(value, Mapping):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_json(v) for v in value]
    return value  # json.dumps raises TypeError on anything else


def json_text(data: Any, indent: int | None = 1) -> str:
    """Strict JSON text of ``data`` (non-finite floats as ``null``), newline-terminated."""
    return json.dumps(finite_json(data), indent=indent, allow_nan=False) + "\n"


def write_json(path: str | os.PathLike[str], data: Any, indent: int | None = 1) -> Path:
    """Write ``data`` as strict JSON (see the module docstring) to ``path`` atomically."""
    return write_text(path, json_text(data, indent))
