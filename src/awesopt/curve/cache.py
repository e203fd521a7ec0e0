"""The user's cache of solved points: one :class:`~awesopt.curve.store.PointStore` per set of
inputs, shared by every run of the user, so that a system solved once is a read in any folder.

Where: ``AWESOPT_CACHE`` (a folder; ``off`` turns the cache off), else the platform's cache
folder (``~/.cache/awesopt/points`` on Linux, ``~/Library/Caches/awesopt/points`` on macOS,
``%LOCALAPPDATA%\\awesopt\\Cache\\points`` on Windows). Its size is bounded by
``AWESOPT_CACHE_SIZE`` (bytes, with an optional ``k``, ``M`` or ``G``; default :data:`DEFAULT_LIMIT`):
when a run opens it, the stores used longest ago are removed until the rest fits.

A results folder's own store (``points/``) stays what it was: locked by its one writer, resumed
after a crash. The cache backs it: a point the folder lacks is read from the cache (and copied
into the folder, so that the folder stands alone), and every point the folder saves is saved in
the cache too. Records in the cache are checked as in the folder (digests, files, agreement with
their cycle); one that fails is named and solved again. Two processes on the same inputs wait
for each other (the second one says so, once), so that the second reads what the first solved.
A cache that cannot be written (a full disk, no permission) is named once and the run goes on
without it: the cache never fails a run.
"""

from __future__ import annotations

import os
import re
import shutil
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

from awesopt.curve.store import STORE_FORMAT, PointStore
from awesopt.errors import AwesoptWarning, InputError
from awesopt.files import lock_file, parse_json, read_regular

#: Default size limit of the cache [bytes]: a power curve's store is 10 to 30 MB, so about a
#: hundred curves.
DEFAULT_LIMIT = 2 << 30

#: A file in each of the cache's stores whose modification time is the store's last use.
USED = "used"

#: How often a run waiting for another run on the same inputs tries again [s].
WAIT_POLL = 0.5

_UNITS = {"": 1, "k": 1 << 10, "m": 1 << 20, "g": 1 << 30}


def cache_folder() -> Path | None:
    """The cache's folder (``AWESOPT_CACHE``, else the platform's cache folder), or None where
    ``AWESOPT_CACHE`` is ``off``."""
    chosen = os.environ.get("AWESOPT_CACHE", "").strip()
    if chosen.lower() in ("off", "0", "no", "false", "none"):
        return None
    if chosen:
        return Path(chosen).expanduser()
    import platformdirs

    return Path(platformdirs.user_cache_dir("awesopt", appauthor=False)) / "points"


def cache_limit() -> int:
    """The cache's size limit [bytes]: ``AWESOPT_CACHE_SIZE`` (``500M``, ``2G``, ``1500000``),
    else :data:`DEFAULT_LIMIT`.

    Raises
    ------
    InputError
        For a value that is not a size.
    """
    text = os.environ.get("AWESOPT_CACHE_SIZE", "").strip()
    if not text:
        return DEFAULT_LIMIT
    found = re.fullmatch(r"(\d+(?:\.\d+)?)\s*([kKmMgG]?)[bB]?", text)
    if found is None:
        raise InputError(f"AWESOPT_CACHE_SIZE={text!r}: expected a size in bytes, such as "
                         "1500000, 500M or 2G")
    return int(float(found.group(1)) * _UNITS[found.group(2).lower()])


@dataclass(frozen=True)
class CachedStore:
    """One store of the cache, as ``awesopt cache info`` lists it.

    Attributes
    ----------
    path : Path
        Its folder.
    points : int
        Saved records (a point per wind speed and phase of the sweep).
    size : int
        Bytes of its files.
    used : float
        Last use, seconds since the epoch.
    awesopt : str
        The version that wrote it.
    """

    path: Path
    points: int
    size: int
    used: float
    awesopt: str


def stores(folder: Path) -> list[CachedStore]:
    """The cache's stores in ``folder`` (folders holding the ``inputs.json`` of a store whose
    fingerprint they are named by), the one used longest ago first. Nothing else in ``folder``
    is listed, so nothing else is ever removed."""
    found = []
    if not folder.is_dir():
        return found
    for entry in folder.iterdir():
        if entry.is_symlink() or not entry.is_dir():
            continue
        try:
            inputs = parse_json(read_regular(entry / "inputs.json", "record"))
            if not str(inputs["fingerprint"]).startswith(entry.name) or len(entry.name) != 16:
                continue
            version = str(inputs.get("identity", {}).get("awesopt", "?"))
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            continue
        size, points = 0, 0
        for path in entry.rglob("*"):
            if path.is_file() and not path.is_symlink():
                size += path.stat().st_size
                points += path.name == "point.json"
        used = entry / USED
        found.append(CachedStore(entry, points, size,
                                 used.stat().st_mtime if used.exists() else entry.stat().st_mtime,
                                 version))
    return sorted(found, key=lambda s: (s.used, s.path.name))


def remove(store: CachedStore) -> bool:
    """Remove one of the cache's stores, unless a run holds it (False then)."""
    fd = lock_file(store.path / "lock")
    if fd is None:
        return False
    try:
        shutil.rmtree(store.path)
    finally:
        os.close(fd)
    return True


def evict(folder: Path, limit: int, keep: str = "") -> list[CachedStore]:
    """Remove the stores used longest ago (never ``keep``, the folder name of the store being
    opened, nor one in use) until the cache fits in ``limit`` [bytes]; the stores removed."""
    found = stores(folder)
    total = sum(s.size for s in found)
    removed = []
    for store in found:
        if total <= limit:
            break
        if store.path.name != keep and remove(store):
            total -= store.size
            removed.append(store)
    return removed


class UserCache:
    """The cache's store for one set of inputs, held for a run: opened with :meth:`open` (which
    waits for another run on the same inputs), closed with :meth:`close`. Its :attr:`store` is
    None once the cache has failed (named once)."""

    def __init__(self, store: PointStore):
        self.store: PointStore | None = store
        self._fd: int | None = None

    @classmethod
    def open(cls, key: str, point_type: type, plan: dict | None = None,
             beside: Path | None = None) -> UserCache | None:
        """The cache's store of ``key`` with this process's lock on it (waiting for the run that
        holds it, after one line saying so), the oldest stores evicted beyond
        :func:`cache_limit`; None where the cache is off, is the store ``beside`` itself (the
        folder of a results folder's store), or cannot be used (named)."""
        folder = cache_folder()
        if folder is None or (beside is not None
                              and (folder / key[:16]).resolve() == Path(beside).resolve()):
            return None
        try:
            limit = cache_limit()
            folder.mkdir(parents=True, exist_ok=True)
            evict(folder, limit, keep=key[:16])
            while True:
                store = PointStore(folder, key, point_type, plan)
                cache = cls(store)
                if cache._wait():
                    (store.root / USED).touch()
                    return cache
        except OSError as exc:
            _name_failure(folder, exc)
            return None

    def _wait(self) -> bool:
        """Take the store's lock, waiting while another process holds it; False where the
        store's folder was removed meanwhile (open it again)."""
        root = self.store.root
        said = False
        while True:
            try:
                self._fd = lock_file(root / "lock")
            except FileNotFoundError:            # removed by another run's eviction
                return False
            if self._fd is not None:
                if (root / "inputs.json").exists():
                    self.store.name_holder()
                    return True
                self.close()
                return False
            if not said:
                print(f"awesopt: waiting for {self.store.holder()}, which is solving the same "
                      f"system (the cache {root}); its points are then read here",
                      file=sys.stderr, flush=True)
                said = True
            time.sleep(WAIT_POLL)

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def load(self, wind: float, section: str = ""):
        """The cache's point (as :meth:`PointStore.load`), or None."""
        if self.store is None:
            return None
        try:
            return self.store.load(wind, section)
        except OSError as exc:
            self._fail(exc)
            return None

    def save(self, point, cycle, section: str = "") -> None:
        """Save a point in the cache too (as :meth:`PointStore.save`)."""
        if self.store is None:
            return
        try:
            self.store.save(point, cycle, section)
        except OSError as exc:
            self._fail(exc)

    def _fail(self, exc: OSError) -> None:
        _name_failure(self.store.root, exc)
        self.store = None


def _name_failure(where: Path, exc: OSError) -> None:
    warnings.warn(f"{where}: the cache of solved points cannot be used ({exc.strerror or exc}); "
                  "this run goes on without it (AWESOPT_CACHE sets its folder, off turns it off)",
                  AwesoptWarning, stacklevel=3)


def describe(folder: Path | None) -> str:
    """``awesopt cache info``: the cache's folder, limit, and every store in it."""
    if folder is None:
        return "the cache is off (AWESOPT_CACHE=off)"
    found = stores(folder)
    total = sum(s.size for s in found)
    lines = [f"cache: {folder}", f"size: {size_text(total)} of {size_text(cache_limit())} "
             f"(AWESOPT_CACHE_SIZE), {len(found)} store(s) of format {STORE_FORMAT}"]
    for s in reversed(found):
        when = time.strftime("%Y-%m-%d %H:%M", time.localtime(s.used))
        lines.append(f"  {s.path.name}  {s.points:5d} points  {size_text(s.size):>9}  last used "
                     f"{when}  awesopt {s.awesopt}")
    return "\n".join(lines)


def size_text(n: int) -> str:
    """``n`` bytes for a reader: ``1.5 GB``, ``320.0 kB``, ``12 B``."""
    for unit, factor in (("GB", 1 << 30), ("MB", 1 << 20), ("kB", 1 << 10)):
        if n >= factor:
            return f"{n / factor:.1f} {unit}"
    return f"{n} B"
