"""The durable store of a sweep's solved points: one folder per set of inputs, one record per wind
speed and phase, safe against crashes and against a second process.

Layout (``ROOT`` is the folder given to the sweep, ``SECTION`` a phase of the sweep such as
``search-lemniscate`` or ``up``)::

    ROOT/<fingerprint[:16]>/inputs.json                  what the fingerprint covers, for a reader
    ROOT/<fingerprint[:16]>/lock                         held by the one process that writes here
    ROOT/<fingerprint[:16]>/SECTION/w_010.00/point.json  the point's record, written last
    ROOT/<fingerprint[:16]>/SECTION/w_010.00/cycle-<digest>.json, trajectory-<digest>.csv

Every file is written atomically (:func:`awesopt.files.write_atomically`). A point's cycle files
are named by their content's digest and written before the record that names them, so a crash at
any moment leaves either the old record with its old files or the new record with its new files:
never a record paired with another solve's trajectory. A record carries the digest of its own
content, so a record edited by hand (a forged status or power, a NaN wind speed) is told from a
solved one. A record that fails its digest, whose files are missing, are not regular files or do
not match their digests, or that cannot be parsed, is named in a warning and solved again.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import platform
import socket
import time
import warnings
from datetime import datetime, timezone
from importlib import resources
from pathlib import Path
from typing import Any

from awesopt import __version__
from awesopt.config import Configuration, dumps
from awesopt.curve.grid import WIND_SPEED_DECIMALS
from awesopt.cycle.integrity import disagreement
from awesopt.cycle.serialization import cycle_from_texts, cycle_texts
from awesopt.errors import AwesoptWarning, InputError
from awesopt.files import lock_file, parse_json, read_regular, write_atomically

#: What decides a solved point beyond its configuration: the base modules and the layers up to the
#: curve (awesopt's packages in import order). Every module in them is part of the store key, so a
#: code change never reuses a point; the layers above (energy, study, outputs, the CLI) compute
#: after the sweep or render, and cannot change one.
SOLVING_MODULES = ("errors.py", "files.py", "runtime.py")
SOLVING_PACKAGES = ("config", "model", "ocp", "cycle", "curve")

RECORD = "point.json"

#: The layout and record format of a store: part of its key, and written to ``inputs.json``. A
#: store of another format is never read (its key differs); :class:`PointStore` names such
#: stores beside it once. 2: awesopt 0.4.0 (the layers as packages, typed records).
STORE_FORMAT = 2

class StoreLocked(InputError):
    """Another process is writing the same store."""


def point_name(wind_speed: float) -> str:
    """The folder of a wind speed's point, e.g. ``w_010.00`` for 10 m/s."""
    return f"w_{wind_speed:0{4 + WIND_SPEED_DECIMALS}.{WIND_SPEED_DECIMALS}f}"


def _ipopt_version() -> str:
    """IPOPT's version, from the shared library that CasADi ships (``libipopt.so.3.14.19``)."""
    import casadi

    folder = Path(casadi.__file__).parent
    names = sorted(p.name for p in folder.glob("libipopt*") if p.name.count(".") >= 3)
    return names[-1] if names else "unknown"


def _source_digest() -> str:
    """Digest of every module that takes part in solving a point (:data:`SOLVING_MODULES` and
    the modules of :data:`SOLVING_PACKAGES`), by their path in the package."""
    digest = hashlib.sha256()
    root = resources.files("awesopt")
    paths = [root / name for name in SOLVING_MODULES]
    paths += [p for package in SOLVING_PACKAGES for p in _python_files(root / package)]
    for path in sorted(paths, key=_package_path):
        digest.update(_package_path(path).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def _python_files(folder) -> list:
    """The .py files of a package folder and its subpackages."""
    found = []
    for entry in folder.iterdir():
        if entry.is_dir():
            found += _python_files(entry)
        elif entry.name.endswith(".py"):
            found.append(entry)
    return found


def _package_path(entry) -> str:
    """``entry``'s path inside the awesopt package, with "/" (the same on every machine)."""
    parts = []
    while entry.name != "awesopt":
        parts.append(entry.name)
        entry = entry.parent
    return "/".join(reversed(parts))


def solver_identity() -> dict[str, str]:
    """Versions of everything that decides a solved point beyond its configuration: awesopt,
    its solving modules' source (every constant of the homotopy, the scaling, the checks),
    CasADi, IPOPT, NumPy and SciPy."""
    import casadi
    import numpy
    import scipy

    return {"awesopt": __version__, "source": _source_digest(), "casadi": casadi.__version__,
            "ipopt": _ipopt_version(), "numpy": numpy.__version__, "scipy": scipy.__version__}


def fingerprint(configuration: Configuration, plan: dict[str, Any]) -> str:
    """Hash of every input of a sweep: configuration (system and numerics), the sweep's plan
    (speeds, anchors, ...) and :func:`solver_identity`."""
    text = json.dumps({"configuration": dumps(configuration), "plan": plan,
                       "identity": solver_identity(), "format": STORE_FORMAT}, sort_keys=True,
                      default=float)
    return hashlib.sha256(text.encode()).hexdigest()


def content_digest(content: str | bytes) -> str:
    """The SHA-256 of ``content`` (text as UTF-8), in hex: what names and checks a stored file."""
    data = content.encode("utf-8") if isinstance(content, str) else content
    return hashlib.sha256(data).hexdigest()


def _record_digest(record: dict) -> str:
    """The digest a record carries: of its point and its files, in a canonical JSON form."""
    return content_digest(json.dumps({"point": record.get("point"), "files": record.get("files")},
                              sort_keys=True))


class PointStore:
    """The solved points of one sweep, ``directory/<key[:16]>/w_XX.XX/``.

    Use it as a context manager: entering takes the store's lock (refused with
    :class:`StoreLocked`, naming the holder, if another process holds it); forked worker
    processes share their parent's lock.

    Parameters
    ----------
    directory : path
        The folder of stores.
    key : str
        :func:`fingerprint` of the sweep.
    point_type : type
        Dataclass of a point's record (its fields are stored as JSON).
    plan : dict, optional
        The sweep's plan, written to ``inputs.json`` for a reader.
    """

    def __init__(self, directory: str | Path, key: str, point_type: type, plan: dict | None = None):
        self.root = Path(directory) / key[:16]
        _refuse_link(self.root)
        self.root.mkdir(parents=True, exist_ok=True)
        self.point_type = point_type
        manifest = self.root / "inputs.json"
        if not manifest.exists():
            write_atomically(manifest, json.dumps({"fingerprint": key, "format": STORE_FORMAT,
                                                   "plan": plan, "identity": solver_identity()},
                                                  indent=1, default=float) + "\n")
        self._lock_fd: int | None = None
        _name_earlier_stores(Path(directory))

    # ---- the lock --------------------------------------------------------------------------
    def __enter__(self) -> "PointStore":
        """Take the store's lock: an OS file lock on ``lock``, which the kernel releases when the
        holder dies (kill -9 included). Forked side processes of a sweep inherit it, so the
        store stays locked until the last of them has exited (a lock library that resets its
        locks in forked children would let a new sweep in beside them)."""
        self._lock_fd = lock_file(self.root / "lock")
        if self._lock_fd is None:
            raise StoreLocked(f"{self.root}: in use by {self.holder()}; wait for it to finish or "
                              "write to another folder")
        self.name_holder()
        return self

    def name_holder(self) -> None:
        """Write ``holder.json``: this process, for a process refused (or waiting) to name."""
        write_atomically(self.root / "holder.json", json.dumps({
            "pid": os.getpid(), "host": socket.gethostname(), "python": platform.python_version(),
            "since": datetime.now(timezone.utc).isoformat(timespec="seconds")}) + "\n")

    def __exit__(self, *exc) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None

    def holder(self) -> str:
        try:
            h = parse_json(read_regular(self.root / "holder.json", "record"))
            return f"process {h['pid']} on {h['host']} (since {h['since']})"
        except (OSError, ValueError, KeyError, TypeError):
            return "another process"

    # ---- points ----------------------------------------------------------------------------
    def _dir(self, wind: float, section: str = "") -> Path:
        return self.root / section / point_name(wind)

    def _record(self, wind: float, warn: bool = True, section: str = "") -> dict | None:
        """The raw record, or None if there is none or it cannot be used (with a warning, unless
        ``warn`` is false)."""
        path = self._dir(wind, section) / RECORD
        if not path.exists():
            return None
        try:
            record = parse_json(read_regular(path, "record"))
            if not isinstance(record, dict) or record.get("digest") != _record_digest(record):
                raise ValueError("its content does not match its digest: edited after it was "
                                 "saved")
            fields = {f.name for f in dataclasses.fields(self.point_type)}
            if not isinstance(record["point"], dict) or set(record["point"]) != fields:
                raise ValueError("its fields are not those of a point")
            files = record["files"]
            if not (isinstance(files, dict) and all(isinstance(k, str) and isinstance(v, str)
                                                    for k, v in files.items())):
                raise ValueError("its files are not a table of names and digests")
            if not abs(record["point"]["wind_speed_reference"] - wind) <= 0.5 * 10 ** -WIND_SPEED_DECIMALS:
                raise ValueError("it belongs to another wind speed")
            return record
        except (OSError, ValueError, KeyError, TypeError) as exc:
            if warn:
                self._discard(path, f"unreadable record ({exc})")
            return None

    def _discard(self, path: Path, why: str) -> None:
        warnings.warn(f"{path}: {why}; this point is solved again", AwesoptWarning, stacklevel=3)

    def load(self, wind: float, section: str = ""):
        """The saved point at ``wind`` [m/s] and its cycle (None for a point without one), or
        None when nothing usable is saved. ``section``: a sub-folder (one per phase of a sweep)."""
        record = self._record(wind, section=section)
        if record is None:
            return None
        try:
            point = self.point_type(**record["point"])
        except (TypeError, ValueError, KeyError, AttributeError) as exc:
            self._discard(self._dir(wind, section) / RECORD, f"unreadable record ({exc})")
            return None
        files = record.get("files")
        if not files:
            return point, None
        folder = self._dir(wind, section)
        try:
            texts = {}
            for name, digest in files.items():
                if Path(name).name != name:
                    raise ValueError(f"{name!r} is not a file name of the point's folder")
                data = read_regular(folder / name, "cycle")
                if content_digest(data) != digest:
                    raise ValueError(f"{name} does not match the digest of its record")
                texts[name] = data.decode("utf-8")
            names = sorted(files, key=lambda n: not n.endswith(".json"))
            if len(names) != 2:
                raise ValueError(f"{len(names)} files, expected a cycle and a trajectory")
            cycle = cycle_from_texts(*(texts[n] for n in names))
        except (OSError, ValueError, KeyError, TypeError, IndexError, AttributeError) as exc:
            self._discard(folder / RECORD, f"incomplete point ({str(exc)[:200]})")
            return None
        why = point_disagreement(point, cycle)
        if why is not None:
            self._discard(folder / RECORD, f"its record disagrees with its cycle ({why})")
            return None
        return point, cycle

    def save(self, point, cycle, section: str = "") -> None:
        """Write a point: its cycle files first (under names of their digests), its record last;
        then remove the files no record names."""
        folder = self._dir(point.wind_speed_reference, section)
        _refuse_link(folder, below=self.root)
        folder.mkdir(parents=True, exist_ok=True)
        files = {}
        if cycle is not None:
            for stem, text in zip(("cycle-{}.json", "trajectory-{}.csv"), cycle_texts(cycle)):
                digest = content_digest(text)
                name = stem.format(digest[:16])
                write_atomically(folder / name, text)
                files[name] = digest
        record = {"point": dataclasses.asdict(point), "files": files, "saved": time.time()}
        record["digest"] = _record_digest(record)
        write_atomically(folder / RECORD, json.dumps(record, indent=1) + "\n")
        for stale in folder.iterdir():
            if stale.name != RECORD and stale.name not in files:
                stale.unlink(missing_ok=True)


def point_disagreement(point, cycle) -> str | None:
    """Why a stored point and the cycle it names disagree (status, summary, or the cycle with
    its own trajectory: :func:`awesopt.cycle.integrity.disagreement`), or None."""
    if point.status != cycle.status:
        return f"the point is {point.status}, its cycle {cycle.status}"
    if point.status != "failed" and point.summary != cycle.summary:
        differs = next(k for k, v in point.summary.as_dict().items()
                       if v != cycle.summary.as_dict()[k])
        return (f"the point's {differs} is {point.summary.as_dict()[differs]!r}, its cycle's "
                f"{cycle.summary.as_dict()[differs]!r}")
    return disagreement(cycle)


class LinkInStore(InputError):
    """A folder of the store that is a symbolic link: the store writes and removes files in its
    folders, and never follows a link out of them."""


def _refuse_link(folder: Path, below: Path | None = None) -> None:
    """Raise :class:`LinkInStore` where ``folder``, or a folder between ``below`` (default: its
    parent) and it, is a symbolic link."""
    path, top = folder, below if below is not None else folder.parent
    while True:
        if path.is_symlink():
            raise LinkInStore(f"{path}: a symbolic link in the point store; awesopt writes and "
                              "removes files only inside its own folders: replace the link by "
                              "a folder")
        if path == top or path.parent == path:
            return
        path = path.parent


def _name_earlier_stores(directory: Path) -> None:
    """A warning naming the stores in ``directory`` of another :data:`STORE_FORMAT` (an earlier
    awesopt's): they are not read, so their points are solved again."""
    earlier = []
    for entry in sorted(directory.iterdir()):
        inputs = entry / "inputs.json"
        if not inputs.is_file():
            continue
        try:
            found = parse_json(read_regular(inputs, "record")).get("format", 1)
        except (OSError, ValueError, AttributeError):
            found = "unreadable"
        if found != STORE_FORMAT:
            earlier.append(f"{entry.name} (format {found})")
    if earlier:
        warnings.warn(f"{directory}: {len(earlier)} store(s) of another awesopt version are not "
                      f"read ({', '.join(earlier[:3])}{', ...' if len(earlier) > 3 else ''}; this "
                      f"version writes format {STORE_FORMAT}): their points are solved again; "
                      "delete them to free the space", AwesoptWarning, stacklevel=3)

