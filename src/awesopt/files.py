"""Files written so that no reader, and no crash, ever sees one half-written; files read only
when they are what they claim to be (a regular file of bounded size)."""

from __future__ import annotations

import contextlib
import errno
import json
import os
import stat
import tempfile
from pathlib import Path

#: Size limits of what awesopt reads [bytes], by kind: a configuration or study file is a page
#: of TOML, a power curve a few hundred rows; a wind record of ten years of 10-minute means is
#: about 20 MB; a saved cycle (its trajectory CSV) of the finest grids is under 2 MB, a record
#: of the store or of a study (JSON) a few kB; a measured flight (MAT) of 50 s at 50 Hz 0.6 MB,
#: an hour of it about 40 MB.
SIZE_LIMITS = {"configuration": 1 << 20, "study": 1 << 20, "power curve": 16 << 20,
               "wind data": 256 << 20, "cycle": 16 << 20, "record": 1 << 20, "awesio": 16 << 20,
               "flight data": 64 << 20}

#: How deep a YAML document awesopt reads may nest (awesIO files nest six levels).
YAML_DEPTH = 32


try:                                     # POSIX: flock, released by the kernel when the holder dies
    import fcntl

    def try_lock(fd: int) -> None:
        """Take an exclusive lock on the open file ``fd`` at once, or raise ``OSError`` (held
        elsewhere); the kernel releases it when the holder's last descriptor closes or the
        holder dies (kill -9 included), and forked children share it."""
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
except ImportError:                      # Windows
    import msvcrt

    def try_lock(fd: int) -> None:
        """Take an exclusive lock on the open file ``fd`` at once, or raise ``OSError``."""
        msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)


def lock_file(path: str | Path) -> int | None:
    """The descriptor of ``path`` (created if needed, never through a link) with this process's
    exclusive lock on it (:func:`try_lock`), or None where another process holds it. Closing
    the descriptor releases the lock."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o644)
    try:
        try_lock(fd)
    except OSError:
        os.close(fd)
        return None
    return fd


class NotARegularFile(OSError):
    """A path that is not a regular file (a folder, a FIFO, a device) or is larger than its
    kind allows: never read, so that ``/dev/zero`` or a named pipe cannot exhaust memory or
    hang."""


def read_regular(path: str | Path, kind: str, follow_links: bool = True) -> bytes:
    """The bytes of ``path``, if it is a regular file within ``SIZE_LIMITS[kind]`` (and, unless
    ``follow_links``, not a symbolic link).

    Raises
    ------
    NotARegularFile
        For a folder, a FIFO, a device or socket, or a file over the limit (``strerror`` says
        which).
    OSError
        As ``open`` raises it (missing file, no permission).
    """
    path = Path(path)
    limit = SIZE_LIMITS[kind]
    if not follow_links and path.is_symlink():
        raise NotARegularFile(errno.ELOOP, "is a symbolic link, which awesopt does not follow "
                              "here", str(path))
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)      # a FIFO opens at once, and is refused
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise NotARegularFile(errno.EISDIR, "is a folder, not a file", str(path))
        if not stat.S_ISREG(info.st_mode):
            raise NotARegularFile(errno.EINVAL, "is not a regular file (a device, pipe or "
                                  "socket)", str(path))
        if info.st_size > limit:
            raise NotARegularFile(errno.EFBIG, f"is {info.st_size} bytes, more than the "
                                  f"{limit >> 20} MiB a {kind} file may have", str(path))
        with os.fdopen(os.dup(fd), "rb") as fh:
            data = fh.read(limit + 1)
        if len(data) > limit:
            raise NotARegularFile(errno.EFBIG, f"is more than the {limit >> 20} MiB a {kind} "
                                  "file may have", str(path))
        return data
    finally:
        os.close(fd)


def parse_json(data: str | bytes):
    """``json.loads``, where a document nested too deeply for the parser raises ``ValueError``
    (as any other malformed document does), not ``RecursionError``."""
    try:
        return json.loads(data)
    except RecursionError:
        raise ValueError("nested too deeply for a document awesopt writes") from None


def parse_yaml(text: str):
    """A YAML document (safe types only), bounded in memory and depth whatever the text: aliases
    (``*name``, which can expand a page into gigabytes) and nesting deeper than
    :data:`YAML_DEPTH` raise ``ValueError`` before anything is built; so does malformed YAML.
    The message never holds the document's values."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    depth = 0
    try:
        for event in yaml.parse(text, Loader=loader):
            if isinstance(event, yaml.AliasEvent):
                raise ValueError("it uses a YAML alias (*name); awesopt reads documents without "
                                 "anchors and aliases")
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > YAML_DEPTH:
                    raise ValueError(f"it nests deeper than {YAML_DEPTH} levels")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        return yaml.load(text, Loader=loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ValueError(f"not valid YAML{where} ({getattr(exc, 'problem', None) or 'malformed'})"
                         ) from None


def write_atomically(path: str | Path, content: str | bytes) -> Path:
    """Write a file so that no reader, and no crash, ever sees it half-written.

    The content goes to a temporary file with a unique name in the same folder, is flushed and
    fsynced, then replaces ``path`` in one ``os.replace``, and the folder is fsynced; two
    writers of the same path never share a temporary file, and the last replace wins whole. On
    any error (a full disk) the temporary file is removed and ``path`` is as it was.
    """
    path = Path(path)
    data = content.encode("utf-8") if isinstance(content, str) else content
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:                            # named by the file it was to write
        if exc.errno is None:
            raise
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if exc.errno is None:
            raise
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    _sync_folder(path.parent)
    return path


def _sync_folder(folder: Path) -> None:
    """fsync a folder, so that a rename in it survives a power cut (where the OS can)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:                                   # a platform without folder handles
        return
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)
