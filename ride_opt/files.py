"""Reading the user's input files (trucks, design problems, sweeps, targets): bounded, regular files, UTF-8.

Every TOML input file is read through :func:`read_input_text` (and :func:`ride_opt.params.read_toml`
on top of it), so a file that is not what it claims gives one line naming the file instead of a
hang or a traceback: a FIFO is not waited on (it is opened without blocking and refused), a
symlink to ``/dev/zero`` or another device is refused before a byte is read, a file above
:data:`ride_opt.limits.INPUT_FILE_BYTES` is refused by its size (and never read past it), and
bytes that are not UTF-8 are reported with their offset.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ride_opt import limits
from ride_opt.errors import ProblemFileError

__all__ = ["read_input_text", "read_input_bytes", "resolve_relative"]


def _kind(mode):
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _name(path):
    text = str(path)
    return repr(text if len(text) <= 80 else text[:40] + f"... ({len(text)} characters)")


def _size(n):
    return f"{n} bytes" + (f" ({n / 2**20:g} MiB)" if n >= 2**20 else "")


def read_input_bytes(path: str | os.PathLike[str], what: str = "input file", max_bytes: int | None = None) -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` of them.

    Parameters
    ----------
    path : str or os.PathLike
        The file (a symlink is followed; its target must be a regular file).
    what : str
        What the file is, for the error message (``"truck file"``, ``"sweep file"``).
    max_bytes : int, optional
        Size bound, default :data:`ride_opt.limits.INPUT_FILE_BYTES` (10 MiB).

    Raises
    ------
    ProblemFileError
        Missing, unreadable, not a regular file (directory, FIFO, device, socket) or larger than the bound.
    """
    max_bytes = limits.INPUT_FILE_BYTES if max_bytes is None else int(max_bytes)
    try:
        # O_NONBLOCK: opening a FIFO does not wait for a writer (it is then refused by its type)
        fd = os.open(os.fspath(path), os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise ProblemFileError(f"{what} {_name(path)} does not exist") from None
    except PermissionError:
        raise ProblemFileError(f"{what} {_name(path)} cannot be read (permission denied)") from None
    except (OSError, ValueError) as exc:
        raise ProblemFileError(f"{what} {_name(path)} cannot be read: {getattr(exc, 'strerror', None) or exc}") \
            from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ProblemFileError(f"{what} {_name(path)} is {_kind(st.st_mode)}, expected a regular (.toml) file")
        if st.st_size > max_bytes:
            raise ProblemFileError(f"{what} {_name(path)} is {st.st_size} bytes, expected at most {_size(max_bytes)}")
        chunks, size = [], 0
        while size <= max_bytes:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > max_bytes:  # grew while being read
            raise ProblemFileError(f"{what} {_name(path)} is more than {_size(max_bytes)}")
        return b"".join(chunks)
    except OSError as exc:
        raise ProblemFileError(f"{what} {_name(path)} cannot be read: {exc.strerror or exc}") from None
    finally:
        os.close(fd)


def read_input_text(path: str | os.PathLike[str], what: str = "input file", max_bytes: int | None = None) -> str:
    """The text of the regular UTF-8 file ``path`` (bounded as :func:`read_input_bytes`).

    Raises
    ------
    ProblemFileError
        As :func:`read_input_bytes`, or bytes that are not UTF-8 (with the offset of the first one).
    """
    data = read_input_bytes(path, what, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ProblemFileError(f"{what} {_name(Path(path))} is not UTF-8 text: byte 0x{data[exc.start]:02x} at "
                               f"offset {exc.start} (line {line})") from None


def resolve_relative(name_or_path: str, base_dir: Path | None) -> str:
    """A truck (or other input) written inside an input file, resolved against that file's folder.

    A name (``"baseline_rear_cab"``: no ``.toml`` suffix, no folder) and an absolute path are returned
    as given; a relative ``.toml`` path (``"../trucks/x.toml"``) is joined to ``base_dir``, the folder
    of the file that names it, never to the working directory.  ``base_dir`` None (a mapping built in
    Python) leaves the path as given.
    """
    if not isinstance(name_or_path, (str, os.PathLike)) or base_dir is None:
        return name_or_path
    p = Path(name_or_path)
    if p.is_absolute() or (p.suffix != ".toml" and len(p.parts) <= 1):
        return name_or_path
    return str(Path(base_dir) / p)
