"""The figures of a curve's cycles, kept in the user's cache of solved points beside the curve's
points (:mod:`awesopt.curve.cache`), so that a rerun into another folder copies them instead of
drawing them again (1.6 s a cycle on a 2-core machine, most of such a rerun's time).

They live in the cache's store of the curve (its fingerprint), under ``figures/``: an index per
cycle, ``<cycle digest>-<drawing digest>.json``, naming each figure's file and its content's
digest, and the PNG files named by that digest. The drawing digest covers the plotting code,
matplotlib's version and awesopt's, so a change in any of them draws again. A figure whose
bytes do not match its digest is drawn again; one that cannot be written is left out: the cache
never fails a run. They go with their store (its size, ``awesopt cache clear``).
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from importlib import resources
from pathlib import Path

from awesopt import __version__
from awesopt.curve.cache import cache_folder
from awesopt.curve.store import content_digest
from awesopt.cycle.result import cycle_digest
from awesopt.files import parse_json, read_regular, write_atomically

FOLDER = "figures"


@lru_cache(maxsize=1)
def drawing_digest() -> str:
    """A digest of what draws a cycle's figures: the plotting module, matplotlib, awesopt."""
    import matplotlib

    source = (resources.files("awesopt") / "outputs" / "plots.py").read_bytes()
    text = source + matplotlib.__version__.encode() + b"\0" + __version__.encode()
    return hashlib.sha256(text).hexdigest()[:16]


class FigureCache:
    """The cached figures of one curve (``fingerprint``), or of none where the cache is off.

    Parameters
    ----------
    fingerprint : str
        The curve's store key (:attr:`awesopt.curve.power_curve.PowerCurve.fingerprint`).
    envelope : bool
        Whether the figures show the envelope's bounds (a figure of each kind is kept apart).
    """

    def __init__(self, fingerprint: str, envelope: bool):
        folder = cache_folder() if fingerprint else None
        self.root = folder / fingerprint[:16] / FOLDER if folder is not None else None
        self.tag = f"{drawing_digest()}{'-envelope' if envelope else ''}"

    def _index(self, cycle) -> Path:
        return self.root / f"{cycle_digest(cycle)}-{self.tag}.json"

    def copy(self, cycle, folder: Path) -> list[Path] | None:
        """The cycle's figures written into ``folder`` from the cache, or None where the cache
        lacks one of them or holds one that does not match its digest."""
        if self.root is None:
            return None
        try:
            index = parse_json(read_regular(self._index(cycle), "record"))
            figures = {}
            for name, digest in index.items():
                data = read_regular(self.root / f"{digest}.png", "cycle")
                if Path(name).name != name or content_digest(data) != digest:
                    return None
                figures[name] = data
        except (OSError, ValueError, AttributeError, TypeError):
            return None
        folder.mkdir(parents=True, exist_ok=True)
        return [write_atomically(folder / name, data) for name, data in figures.items()]

    def keep(self, cycle, paths: list[Path]) -> None:
        """Keep the figures just drawn at ``paths`` for the next run (nothing where the cache is
        off or cannot be written)."""
        if self.root is None or not self.root.parent.is_dir():
            return
        try:
            self.root.mkdir(exist_ok=True)
            index = {}
            for path in paths:
                data = Path(path).read_bytes()
                index[Path(path).name] = digest = content_digest(data)
                write_atomically(self.root / f"{digest}.png", data)
            write_atomically(self._index(cycle), json.dumps(index, sort_keys=True) + "\n")
        except OSError:
            pass
