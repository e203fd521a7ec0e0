"""A results folder, owned by one run at a time and knowing what wrote it.

A command that writes results (``assess``, ``power-curve``, ``cycle``, ``assess --model
quasi-steady``, ``study``) opens its ``--out`` folder as a :class:`ResultsFolder` before any
expensive work:

1. it takes the folder's lock (``.awesopt.lock``, an OS file lock that the kernel releases when
   the holder dies), so that a second run into the same folder is refused at once, whatever
   its inputs;
2. it refuses a folder in which a path it writes or removes (its outputs, ``cycles/``,
   ``points/``, ``cases/``) is a symbolic link: a run never follows a link out of its folder;
3. it reads ``manifest.json``: a folder written by another kind of run, or by another
   configuration, is refused in one line, and so is one that holds files of an output's name
   that no manifest lists (the user's own); with ``force`` those results are moved aside into
   ``superseded-<UTC time>/`` (never deleted) and the folder starts afresh;
4. before each batch of writes the run lists the files in the manifest (:meth:`claim`), and at
   the end (:meth:`finish`) it removes the files of its own earlier runs that it did not write
   again, only those, and writes the manifest of the finished run.

The point store ``points/`` is a cache (:mod:`awesopt.curve.store`, keyed by every input): it is
never listed, moved or removed here.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from awesopt.config import Configuration, dumps
from awesopt.energy.summary import RESULTS_SCHEMA
from awesopt.errors import InputError
from awesopt.files import lock_file, parse_json, read_regular, write_atomically

MANIFEST = "manifest.json"
LOCK = ".awesopt.lock"

#: The files each kind of run writes at the top of its folder (beside ``cycles/`` or ``cases/``).
KIND_FILES = {
    "assess": ("power_curve.csv", "families.csv", "power_curve.awesio.yml",
               "power_curve.awesio.npz", "operational_constraints.awesio.yml", "summary.json",
               "assessment.png",
               "report.html", "plotly.min.js", "config.toml", MANIFEST),
    "power-curve": ("power_curve.csv", "families.csv", "power_curve.png", "config.toml",
                    MANIFEST),
    "cycle": ("cycle.json", "trajectory.csv", "path.png", "timeseries.png", "config.toml",
              MANIFEST),
    "quasi-steady": ("power_curve_quasi_steady.csv", "summary_quasi_steady.json", "config.toml",
                     MANIFEST),
    "study": ("study.csv", "study_aep.png", "study_power_curves.png", "study.html",
              "plotly.min.js", "config.toml", MANIFEST),
    "site": ("study.csv", "study_aep.png", "study_power_curves.png", "study.html",
             "plotly.min.js", "config.toml", "site.json", "power_curves.awesio.yml", "site.png",
             MANIFEST),
    "validation": ("validation.csv", "validation.json", "validation.html", "refit.toml",
                   "validation_tension.png", "validation_loads.png",
                   "validation_coefficients.png", "validation_prediction.png",
                   "validation_phase.png", "validation_paths.png", "config.toml", MANIFEST),
}
#: Folders below which runs write (a cycle per point, a study's cases, the point store).
TREES = ("cycles", "cases", "points")
#: A point's cycle folder, ``cycles/w_10.00`` (:func:`awesopt.curve.power_curve.cycle_folder`).
CYCLE_FOLDER = re.compile(r"w_\d{2,}\.\d{2}")

class FolderRefused(InputError):
    """A results folder that this run may not write: in use, of another run, holding a link
    out of it, or holding files no awesopt run wrote."""


@dataclass(frozen=True)
class Owner:
    """What wrote a results folder: the kind of run and the digest of its configuration."""

    kind: str            #: a key of :data:`KIND_FILES`
    configuration: str   #: sha256 of the configuration's TOML (:func:`configuration_digest`)
    system: str = ""     #: the configuration's name, for messages

    def describe(self) -> str:
        return f"an `awesopt {self.kind}` run" + (f" of {self.system!r}" if self.system else "")


def configuration_digest(configuration: Configuration) -> str:
    """sha256 of the configuration as TOML (:func:`awesopt.config.dumps`)."""
    return hashlib.sha256(dumps(configuration).encode()).hexdigest()


def owner_of(kind: str, configuration: Configuration) -> Owner:
    """The owner a run of ``kind`` on ``configuration`` writes into its manifest."""
    if kind not in KIND_FILES:
        raise ValueError(f"kind {kind!r}: expected one of {sorted(KIND_FILES)}")
    return Owner(kind, configuration_digest(configuration), configuration.name)


def read_manifest(folder: Path) -> dict | None:
    """The folder's ``manifest.json`` as a dict, or None where there is none; raises
    :class:`FolderRefused` for one that is not an awesopt manifest."""
    path = folder / MANIFEST
    if not os.path.lexists(path):
        return None
    try:
        manifest = parse_json(read_regular(path, "record"))
    except (OSError, ValueError) as exc:          # parse_json: deep nesting is a ValueError
        raise FolderRefused(f"{path}: not a manifest awesopt wrote ({_why(exc)}); choose another "
                            "--out, or --force to move the folder's results aside") from None
    if not isinstance(manifest, dict):
        raise FolderRefused(f"{path}: not a manifest awesopt wrote (not a JSON object); choose "
                            "another --out, or --force to move the folder's results aside")
    return manifest


def _why(exc: BaseException) -> str:
    return getattr(exc, "strerror", None) or type(exc).__name__


def manifest_owner(folder: Path, manifest: dict) -> Owner | None:
    """The owner a manifest names; for a manifest of awesopt 0.11.0 or earlier (no owner), the
    kind from its command line and the digest of the folder's ``config.toml`` as this version
    reads it (None where neither can be told)."""
    owner = manifest.get("owner")
    if isinstance(owner, dict):
        try:
            return Owner(str(owner["kind"]), str(owner["configuration"]),
                         str(owner.get("system", "")))
        except KeyError:
            return None
    words = str(manifest.get("command", "")).split()
    kind = words[1] if len(words) > 1 else ""
    if kind == "assess" and "quasi-steady" in words:
        kind = "quasi-steady"
    if kind not in KIND_FILES:
        return None
    from awesopt.config import load

    try:
        configuration = load(folder / "config.toml")
    except InputError:
        return Owner(kind, "", "")
    return owner_of(kind, configuration)


def earlier_files(folder: Path, manifest: dict, kind: str) -> set[str]:
    """The files an earlier run wrote, relative to the folder: the manifest's list, or for a
    manifest of schema 1 (no list) the outputs of its kind and the cycle folders' files that
    are there."""
    listed = manifest.get("files")
    if isinstance(listed, list):
        return {f for f in listed if isinstance(f, str) and _relative(f)}
    found = {name for name in KIND_FILES[kind] if (folder / name).is_file()}
    cycles = folder / "cycles"
    if cycles.is_dir() and not cycles.is_symlink():
        for entry in cycles.iterdir():
            if CYCLE_FOLDER.fullmatch(entry.name) and entry.is_dir() and not entry.is_symlink():
                found.update(f"cycles/{entry.name}/{f.name}" for f in entry.iterdir()
                             if f.is_file() and f.name in KIND_FILES["cycle"])
    return found


def _relative(name: str) -> bool:
    """A path a manifest may list: relative, inside the folder, of '/'-separated names."""
    parts = name.split("/")
    return bool(name) and not name.startswith("/") and all(p not in ("", ".", "..") for p in parts)


def links(folder: Path, kind: str) -> list[Path]:
    """The symbolic links among the paths a run of ``kind`` writes or removes in ``folder``:
    its files, and everything below :data:`TREES`."""
    found = [folder / name for name in KIND_FILES[kind] if (folder / name).is_symlink()]
    for tree in TREES:
        top = folder / tree
        if top.is_symlink():
            found.append(top)
            continue
        for root, dirs, files in os.walk(top):        # followlinks=False: links are listed
            found += [Path(root) / n for n in dirs + files if os.path.islink(Path(root) / n)]
    return found


def strangers(folder: Path, kind: str, own: set[str]) -> list[str]:
    """Files where a run of ``kind`` writes that no manifest lists: the kind's files at the top,
    and every file of the cycle folders (``cycles/w_10.00/...``)."""
    found = [name for name in KIND_FILES[kind]
             if name != MANIFEST and os.path.lexists(folder / name) and name not in own]
    cycles = folder / "cycles"
    if cycles.is_dir():
        for entry in sorted(cycles.iterdir()):
            if CYCLE_FOLDER.fullmatch(entry.name) and entry.is_dir():
                found += [f"cycles/{entry.name}/{f.name}" for f in sorted(entry.iterdir())
                          if f"cycles/{entry.name}/{f.name}" not in own]
    return found


class ResultsFolder:
    """A results folder held by this run (see the module's description).

    Use it as a context manager: entering takes the lock and checks the folder (refused with
    :class:`FolderRefused`, in one line), and claims it for ``owner`` in its manifest.

    Parameters
    ----------
    path : path
        The folder (created if needed).
    owner : Owner
        This run (:func:`owner_of`).
    force : bool
        Move the results of another run (or files no run listed) aside instead of refusing.
    provenance : dict, optional
        What the manifest records beside the owner and the files (versions, date, command line:
        :func:`awesopt.outputs.write.manifest`).
    """

    def __init__(self, path: str | Path, owner: Owner, force: bool = False,
                 provenance: dict | None = None):
        self.path = Path(path)
        self.owner = owner
        self.force = force
        self.provenance = dict(provenance or {})
        self.own: set[str] = set()         # files of this owner's earlier runs, and claimed ones
        self.superseded: Path | None = None
        self.removed: list[Path] = []
        self._lock_fd: int | None = None

    # ---- entering: the lock, the checks, the claim --------------------------------------------
    def __enter__(self) -> "ResultsFolder":
        self.path.mkdir(parents=True, exist_ok=True)
        self._lock()
        try:
            self._check()
            self._write_manifest("running")
        except BaseException:
            self._unlock()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self._unlock()

    def _lock(self) -> None:
        path = self.path / LOCK
        if os.path.islink(path):
            raise FolderRefused(f"{path}: a symbolic link; awesopt follows no link out of its "
                                "results folder: remove it")
        self._lock_fd = lock_file(path)
        if self._lock_fd is None:
            raise FolderRefused(f"{self.path}: another awesopt run is writing this folder; wait "
                                "for it to finish or choose another --out")

    def _unlock(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None

    def _check(self) -> None:
        found = links(self.path, self.owner.kind)
        if found:
            raise FolderRefused(f"{found[0]}: a symbolic link (to {os.readlink(found[0])}); "
                                "awesopt writes only inside its results folder and follows no "
                                "link out of it: replace the link, or choose another --out")
        manifest = read_manifest(self.path) if not self.force else _quiet_manifest(self.path)
        earlier = manifest_owner(self.path, manifest) if manifest is not None else None
        own = earlier_files(self.path, manifest, earlier.kind) if earlier is not None else set()
        if earlier is not None and earlier != _comparable(self.owner, earlier):
            if not self.force:
                what = ("another configuration" if earlier.kind == self.owner.kind
                        else earlier.describe())
                raise FolderRefused(f"{self.path}: holds the results of {what}; choose another "
                                    "--out, or --force to move them aside (nothing is deleted)")
            self._move_aside(own | set(strangers(self.path, self.owner.kind, set())))
            own = set()
        elif manifest is not None and earlier is None:
            if not self.force:
                raise FolderRefused(f"{self.path / MANIFEST}: not a manifest of an awesopt run; "
                                    "choose another --out, or --force to move the folder's "
                                    "results aside")
            self._move_aside({MANIFEST})
        foreign = strangers(self.path, self.owner.kind, own)
        if foreign:
            if not self.force:
                raise FolderRefused(f"{self.path / foreign[0]}: not written by an awesopt run "
                                    f"into this folder ({len(foreign)} such file"
                                    f"{'s' if len(foreign) > 1 else ''}); choose another --out, "
                                    "or --force to move them aside (nothing is deleted)")
            self._move_aside(set(foreign))
        self.own = own

    def _move_aside(self, names: set[str]) -> None:
        """Move ``names`` (relative paths) into ``superseded-<UTC time>/``, keeping their paths."""
        present = sorted(n for n in names if os.path.lexists(self.path / n))
        if not present:
            return
        if self.superseded is None:
            stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
            self.superseded = self.path / f"superseded-{stamp}"
            suffix = 1
            while self.superseded.exists():
                suffix += 1
                self.superseded = self.path / f"superseded-{stamp}-{suffix}"
        for name in present:
            target = self.superseded / name
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(self.path / name, target)
        _remove_empty_folders(self.path, present)

    # ---- writing -------------------------------------------------------------------------------
    def claim(self, names) -> None:
        """Record ``names`` (paths relative to the folder, or absolute inside it) in the manifest
        before they are written, so that a crash leaves no file of this run unlisted."""
        names = {self.relative(n) for n in names}
        if not names <= self.own:
            self.own |= names
            self._write_manifest("running")

    def finish(self, written) -> Path:
        """The run wrote ``written`` (paths): remove the files of this owner's earlier runs that
        it did not write again (only listed files, never a link's target; kept in
        :attr:`removed`), then write the finished run's manifest, which lists ``written``.
        Returns the manifest's path."""
        now = {self.relative(p) for p in written} | {MANIFEST}
        removed = []
        for name in sorted(self.own - now):
            path = self.path / name
            if path.is_file() and not path.is_symlink() and not _below_link(self.path, name):
                path.unlink()
                removed.append(path)
        _remove_empty_folders(self.path, [str(p.relative_to(self.path)) for p in removed])
        self.own = now
        self.removed = removed
        self._write_manifest("complete")
        return self.path / MANIFEST

    def relative(self, path) -> str:
        """``path`` (absolute inside the folder, or relative to it) relative to the folder."""
        path = Path(path)
        if path.is_absolute():
            path = path.relative_to(self.path.absolute() if not self.path.is_absolute()
                                    else self.path)
        name = path.as_posix()
        if not _relative(name):
            raise ValueError(f"{name!r} is not a path inside {self.path}")
        return name

    def _write_manifest(self, state: str) -> None:
        owner = {"kind": self.owner.kind, "configuration": self.owner.configuration,
                 "system": self.owner.system}
        document = {"results_schema": RESULTS_SCHEMA, "owner": owner, "state": state,
                    **self.provenance, "files": sorted(self.own | {MANIFEST})}
        write_atomically(self.path / MANIFEST, json.dumps(document, indent=2) + "\n")


def _comparable(owner: Owner, earlier: Owner) -> Owner:
    """``owner`` as an earlier manifest can tell it: a schema-1 manifest names no system, and
    one whose configuration could not be read names none."""
    return Owner(owner.kind, owner.configuration if earlier.configuration else "",
                 owner.system if earlier.system else "")


def _quiet_manifest(folder: Path) -> dict | None:
    """With ``force``: the manifest, or None where it cannot be read (it is moved aside)."""
    try:
        return read_manifest(folder)
    except FolderRefused:
        return {"owner": {"kind": "unknown", "configuration": ""}, "files": [MANIFEST]}


def _below_link(folder: Path, name: str) -> bool:
    """Whether a folder on the way from ``folder`` to ``name`` is a symbolic link."""
    path = folder
    for part in name.split("/")[:-1]:
        path = path / part
        if path.is_symlink():
            return True
    return False


def _remove_empty_folders(folder: Path, names) -> None:
    """Remove the folders of ``names`` (relative paths) that are left empty, up to ``folder``."""
    parents = sorted({p for n in names for p in Path(n).parents if str(p) != "."},
                     key=lambda p: -len(p.parts))
    for parent in parents:
        path = folder / parent
        if path.is_dir() and not path.is_symlink() and not any(path.iterdir()):
            path.rmdir()

