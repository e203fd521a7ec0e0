"""Design, scaling and sensitivity studies: one power curve per case, the cases on Dask.

A study file (TOML) names a base (a preset or a configuration file), the wind resources, the
wind speeds, optional numerics for every case, and its cases in one of three kinds:

``one_at_a_time``
    each listed field (a dotted path into the configuration, e.g.
    ``"envelope.tether_length_max" = [465.0, 600.0]``) varied alone from the base;
``grid``
    the full product of the listed fields;
``scale``
    the aircraft scaled geometrically by span factors s (:func:`scaled`).

The base is always the first case. Every case is built and validated before any solve, with the
configuration's one-line errors naming the field. With ``from_base = true`` every other case
starts each wind speed from the base case's verified cycle there, once the base is solved: a
continuation in the design instead of the case's own continuation
(:meth:`awesopt.curve.sweep.Sweep.from_base`). The case's family search still runs beside it,
and where it finds a family more than 0.5 % above the curve at an anchor, the case's own
continuation runs too and the better is kept at each speed; between the anchors a family the
base does not have can still be missed (``benchmarks/from_base.py``, docs/tuning.md). So it is
not the default. Each case is one Dask task
(:func:`run_case`: the case's assessment, its sweep in the worker's one process, its points saved
in the study's store as they are solved, so a task retried after its worker died resumes). By
default the cases run on a :class:`distributed.LocalCluster` of one single-threaded worker
process per core (IPOPT and MUMPS are not thread-safe); ``scheduler`` connects to an existing
cluster instead. The results travel back to the client, which writes every output: a cluster
whose workers share no file system with the client works too (their points are then saved on
the worker's machine).
"""

from __future__ import annotations

import hashlib
import itertools
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from awesopt import config as config_module
from awesopt.config import ConfigError, Configuration, dumps
from awesopt.config.schema import suggest
from awesopt.config.toml import parse
from awesopt.curve.grid import wind_speed_grid
from awesopt.energy.wind_resource import WindResource, iec_class
from awesopt.errors import read_user_text

KINDS = ("one_at_a_time", "grid", "scale")
#: The most cases a study file may make unless the caller raises it (``--max-cases``): each
#: case is a whole power curve (minutes to an hour), so a 1000 x 1000 grid is a slip.
MAX_CASES = 200
#: The span factors a scaling study takes: a tenth to ten times the base aircraft (beyond,
#: the scaled masses and inertias leave any physical range and overflow at 1e200).
SPAN_FACTOR_RANGE = (0.1, 10.0)
#: The largest mass exponent kappa of a scaling study (mass ~ s^kappa): measured aircraft
#: families lie between 2 and 3 (3 is geometric similarity at constant density).
MAX_MASS_EXPONENT = 5.0


# --------------------------------------------------------------------------------------------
# The study file
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Case:
    """One configuration of a study.

    Attributes
    ----------
    name : str
        ``"base"``, or the varied values, e.g. ``"envelope.tether_length_max = 600"``.
    key : str
        Its folder name under ``cases/`` (position and a slug of the name).
    values : dict
        The varied fields (dotted paths, or ``span_factor``) and their values for this case.
    configuration : Configuration
    """

    name: str
    key: str
    values: dict
    configuration: Configuration

    @property
    def digest(self) -> str:
        """What the case's results depend on (its configuration): a changed case is re-solved."""
        return hashlib.sha256(dumps(self.configuration).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Study:
    """A parsed and validated study file.

    Attributes
    ----------
    name : str
    kind : str
        One of :data:`KINDS`.
    fields : tuple of str
        The varied fields, in the file's order.
    cases : tuple of Case
        The base first.
    resources : tuple of WindResource
    wind_speeds : ndarray or None
        Reference wind speeds of every power curve [m/s] (None: the default grid).
    from_base : bool
        The other cases start from the base case's verified cycles (module notes; default
        false).
    base_from_seeds : bool
        The base case itself starts from the shipped seeds of the preset whose system it has
        but for its site, moved to its wind (:func:`awesopt.cycle.seeds.moved_seeds`), with
        its family search beside (a site's first profile; default false).
    families_from_base : bool
        With ``from_base``, the other cases' family searches carry the base case's optima, one
        warm solve a start, instead of their cold starts (a site's profiles, whose wind shapes
        differ by a few per cent; default false: a design change may make a family the base
        lacks, and each case searches cold).
    """

    name: str
    kind: str
    fields: tuple[str, ...]
    cases: tuple[Case, ...]
    resources: tuple[WindResource, ...]
    wind_speeds: np.ndarray | None
    from_base: bool = False
    base_from_seeds: bool = False
    families_from_base: bool = False


def _error(where: str, what: str) -> ConfigError:
    return ConfigError(f"{where}: {what}")


def _configure(base: Configuration, values: dict) -> Configuration:
    """The base with the dotted-path ``values`` set, validated like a file (a path that is not
    a field is named as it is; a value out of range with its case)."""
    for path in values:
        config_module.value_at(base, path)
    try:
        return config_module.override(base, values)
    except ConfigError as exc:
        shown = ", ".join(f"{k} = {v!r}" for k, v in values.items())
        raise ConfigError(f"case {shown}: {exc}") from None


def scaled(base: Configuration, span_factor: float, mass_exponent: float) -> Configuration:
    """The base aircraft scaled geometrically by the span factor s.

    Rules: spans and chords times s, wing area times s^2, mass times s^kappa, every moment of
    inertia times s^(kappa + 2) (mass times a length squared); the tether sized for the same
    stress under loads that grow with the wing area: diameter times s, mass per length times s^2;
    the tension bounds times s^2. Non-dimensional aerodynamics, speeds, angles, rates, the
    tether-length, altitude and period bounds, the ground station and the site are unchanged
    (vary them with ``grid`` or ``one_at_a_time`` where they should move too).
    """
    s, kappa = float(span_factor), float(mass_exponent)
    a, t, e = base.system.aircraft, base.system.tether, base.system.envelope
    inertia = s ** (kappa + 2.0)
    return config_module.replace(
        base,
        aircraft={"wing_span": a.wing_span * s, "chord": a.chord * s,
                  "wing_area": a.wing_area * s**2, "mass": a.mass * s**kappa,
                  "inertia_xx": a.inertia_xx * inertia, "inertia_yy": a.inertia_yy * inertia,
                  "inertia_zz": a.inertia_zz * inertia, "inertia_xz": a.inertia_xz * inertia},
        tether={"diameter": t.diameter * s, "linear_density": t.linear_density * s**2},
        envelope={"tension_min": e.tension_min * s**2, "tension_max": e.tension_max * s**2})


def slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.]+", "-", text).strip("-")[:60] or "case"


def _values_table(doc: dict, kind: str) -> dict[str, list]:
    """The varied fields of a one_at_a_time or grid table: non-empty lists of numbers."""
    table = doc[kind]
    if not isinstance(table, dict) or not table:
        raise _error(kind, "expected a table of fields, each with a list of values")
    out = {}
    for path, values in table.items():
        if not isinstance(values, list) or not values:
            raise _error(f"{kind}.{path}", f"expected a non-empty list of values, got {values!r}")
        out[path] = values
    return out


def _check_count(count: int, max_cases: int) -> None:
    """Refuse a study of more than ``max_cases`` cases, before any case is built."""
    if count > max_cases:
        raise _error("study", f"{count} cases (the base included); a study runs at most "
                     f"{max_cases} unless --max-cases (max_cases=) raises the limit")


def _cases(base: Configuration, kind: str, doc: dict,
           max_cases: int) -> tuple[tuple[str, ...], list[Case]]:
    """The study's fields and cases (the base first), each validated."""
    specs: list[tuple[str, dict, Configuration]] = [("base", {}, base)]
    if kind == "scale":
        table = doc["scale"]
        unknown = set(table) - {"span_factors", "mass_exponent"}
        if unknown:
            raise _error(f"scale.{sorted(unknown)[0]}", "unknown key; allowed keys are "
                         "span_factors, mass_exponent")
        if "mass_exponent" not in table:
            raise _error("scale.mass_exponent", "missing required key (mass grows as "
                         "span^mass_exponent; 3 is geometric similarity at constant density)")
        kappa = table["mass_exponent"]
        if not (isinstance(kappa, (int, float)) and not isinstance(kappa, bool)
                and 0 < kappa <= MAX_MASS_EXPONENT):
            raise _error("scale.mass_exponent", f"= {kappa!r}: must be a number > 0 and <= "
                         f"{MAX_MASS_EXPONENT:g}")
        factors = table.get("span_factors")
        low, high = SPAN_FACTOR_RANGE
        if not isinstance(factors, list) or not factors or not all(
                isinstance(f, (int, float)) and not isinstance(f, bool) and low <= f <= high
                for f in factors):
            raise _error("scale.span_factors", f"= {factors!r}: expected a non-empty list of "
                         f"numbers from {low:g} to {high:g}")
        _check_count(len(factors) + 1, max_cases)
        fields = ("span_factor",)
        for f in factors:
            try:
                configuration = scaled(base, f, kappa)
            except (ConfigError, OverflowError) as exc:
                raise ConfigError(f"scale, span factor {f!r}: {exc}") from None
            specs.append((f"span x {f:g}", {"span_factor": float(f)}, configuration))
    else:
        table = _values_table(doc, kind)
        fields = tuple(table)
        counts = [len(values) for values in table.values()]
        _check_count(1 + (sum(counts) if kind == "one_at_a_time" else math.prod(counts)),
                     max_cases)
        if kind == "one_at_a_time":
            combos = [{path: v} for path, values in table.items() for v in values]
        else:
            combos = [dict(zip(fields, vs)) for vs in itertools.product(*table.values())]
        for values in combos:
            name = ", ".join(f"{k} = {v:g}" if isinstance(v, (int, float)) else f"{k} = {v}"
                             for k, v in values.items())
            specs.append((name, values, _configure(base, values)))
    cases, seen = [], {}
    for name, values, configuration in specs:
        digest = dumps(configuration)
        if digest in seen:               # a listed value equal to the base's: the base's case
            continue
        seen[digest] = name
        cases.append(Case(name, f"{len(cases):02d}-{slug(name)}", values, configuration))
    return fields, cases


def _resources(doc: dict, base: Configuration) -> tuple[WindResource, ...]:
    names = doc.get("wind_resources", ["1A", "2A"])
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise _error("wind_resources", f"= {names!r}: expected a non-empty list of IEC classes "
                     "such as \"1A\", \"II\"")
    height = doc.get("class_mean_height")
    return tuple(iec_class(n, None, height, base.system.site) for n in names)


def _base(doc: dict, root: Path) -> Configuration:
    base = doc.get("base")
    if not isinstance(base, str) or not base:
        raise _error("base", "missing: a preset name (" + ", ".join(config_module.preset_names())
                     + ") or a configuration file")
    if base in config_module.preset_names():
        configuration = config_module.load_preset(base)
    else:
        path = Path(base) if Path(base).is_absolute() else root / base
        if not path.is_file():
            raise _error("base", f"{base!r} is neither a preset ("
                         + ", ".join(config_module.preset_names()) + f") nor a file ({path})")
        configuration = config_module.load(path)
    if "numerics" in doc:
        if not isinstance(doc["numerics"], dict):
            raise _error("numerics", "expected a table")
        configuration = config_module.replace(configuration, numerics=doc["numerics"])
    return configuration


def loads(text: str, source: str = "<string>", root: str | Path = ".",
          max_cases: int = MAX_CASES) -> Study:
    """Parse and validate a study file's text (``root``: where a relative base file lives; at
    most ``max_cases`` cases)."""
    try:
        doc = parse(text, source)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    allowed = ("name", "description", "base", "wind_resources", "class_mean_height",
               "wind_speeds", "numerics", "from_base", *KINDS)
    for key in doc:
        if key not in allowed:
            raise _error(key, f"unknown key{suggest(key, list(allowed))}; "
                         f"allowed top-level keys are {', '.join(allowed)}")
    kinds = [k for k in KINDS if k in doc]
    if len(kinds) != 1:
        raise _error("study", f"needs exactly one of {', '.join(KINDS)} (found "
                     f"{', '.join(kinds) or 'none'})")
    base = _base(doc, Path(root))
    speeds = doc.get("wind_speeds")
    if speeds is not None:
        if not isinstance(speeds, list) or not speeds:
            raise _error("wind_speeds", f"= {speeds!r}: expected a non-empty list [m/s]")
        try:
            speeds = wind_speed_grid(speeds)
        except (ValueError, TypeError) as exc:
            raise _error("wind_speeds", str(exc)) from None
    fields, cases = _cases(base, kinds[0], doc, max_cases)
    name = doc.get("name", Path(source).stem)
    from_base = doc.get("from_base", False)
    if not isinstance(from_base, bool):
        raise _error("from_base", f"= {from_base!r}: expected true or false")
    return Study(str(name), kinds[0], fields, tuple(cases), _resources(doc, base), speeds,
                 from_base)


def load(path: str | Path, max_cases: int = MAX_CASES) -> Study:
    """Read, parse and validate a study file (at most ``max_cases`` cases)."""
    path = Path(path)
    return loads(read_user_text(path, "the study file", ConfigError, "study"), str(path),
                 path.parent, max_cases)
