"""Write the reference pages that are generated from the code, so that they cannot drift:
``docs/reference/configuration.md`` (every field of a configuration: its unit, range, default,
the ``ap2`` preset's value and that value's source, from the schema and the preset file) and
``docs/reference/cli.md`` (every command and option, from the parser) and
``docs/reference/outputs.md`` (the files of each kind of run and the columns of the tables, from
the results folders' own lists and the quantity registry).

    python docs/generate.py           # write the pages
    python docs/generate.py --check   # exit 1 where a committed page differs (tests/test_docs.py)
    python docs/generate.py --figure  # the README's figure, docs/power-curve.png
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
import typing
from pathlib import Path

DOCS = Path(__file__).resolve().parent
PAGES = {"configuration": DOCS / "reference" / "configuration.md",
         "cli": DOCS / "reference" / "cli.md",
         "outputs": DOCS / "reference" / "outputs.md"}


# ----------------------------------------------------------------------------------------------
# The configuration
# ----------------------------------------------------------------------------------------------

def _sources(preset_text: str) -> dict[str, str]:
    """The comment on each ``key = value`` line of a preset file, by dotted key."""
    sources, table, last = {}, "", None
    for line in preset_text.splitlines():
        head = re.match(r"\s*\[([\w.]+)\]", line)
        if head:
            table, last = head.group(1), None
            continue
        entry = re.match(r"\s*(\w+)\s*=\s*[^#]*?(?:#\s*(.*))?$", line)
        if entry:
            key = f"{table}.{entry.group(1)}" if table else entry.group(1)
            sources[key], last = (entry.group(2) or "").strip(), key
        elif last and re.match(r"\s+#", line):                 # a comment continued
            sources[last] = (sources[last] + " " + line.strip().lstrip("#").strip()).strip()
    return sources


def _range(meta: dict) -> str:
    from awesopt.config.schema import _describe_range

    text = _describe_range(meta)
    if meta.get("length"):
        text = (text + ", " if text else "") + f"{meta['length']} values"
    return text


def _type(tp) -> str:
    if typing.get_origin(tp) is typing.Literal:
        return " or ".join(f"`{a}`" for a in typing.get_args(tp))
    return getattr(tp, "__name__", str(tp)).replace("typing.", "")


def _default(f) -> str:
    if f.default is not dataclasses.MISSING:
        return f"`{f.default!r}`" if not isinstance(f.default, tuple) else \
            "`[" + ", ".join(f"{v:g}" for v in f.default) + "]`"
    if f.default_factory is not dataclasses.MISSING:
        return "table"
    return "required"


def _value(value) -> str:
    if isinstance(value, float):
        return f"`{value:g}`"
    if isinstance(value, (list, tuple)):
        return "`[" + ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value) + "]`"
    return f"`{value}`"


def _rows(cls, prefix: str, preset: dict, sources: dict) -> list[str]:
    hints = typing.get_type_hints(cls)
    rows = []
    for f in dataclasses.fields(cls):
        path = f"{prefix}.{f.name}" if prefix else f.name
        tp = hints[f.name]
        if dataclasses.is_dataclass(tp):
            rows += _rows(tp, path, preset.get(f.name, {}) if isinstance(preset, dict) else {},
                          sources)
            continue
        meta = dict(f.metadata)
        here = preset.get(f.name) if isinstance(preset, dict) else None
        doc = meta.get("doc", "").replace("|", "\\|")
        source = sources.get(path, "").replace("|", "\\|")
        rows.append(f"| `{path}` | {meta.get('unit', '')} | {doc} | {_type(tp)} | "
                    f"{_range(meta)} | {_default(f)} | "
                    f"{_value(here) if here is not None else ''} | {source} |")
    return rows


def configuration_reference() -> str:
    """The configuration page (Markdown)."""
    from awesopt.config import load_preset, to_dict
    from awesopt.config.numerics import Numerics
    from awesopt.config.toml import preset_text
    from awesopt.config.system import (
        Aircraft,
        BodyTableAerodynamics,
        Envelope,
        GroundStation,
        PolynomialAerodynamics,
        Site,
        Tether,
    )

    presets = {n: (to_dict(load_preset(n)), _sources(preset_text(n)))
               for n in ("ap2", "ap2-malz2019")}
    sections = [
        ("Aircraft", "[aircraft]", Aircraft, "aircraft", "ap2"),
        ("Aerodynamics: the reference paper's polynomials (`model = \"polynomial\"`)",
         "[aerodynamics]", PolynomialAerodynamics, "aerodynamics", "ap2"),
        ("Aerodynamics: the body-axis table of Malz et al. 2019 (`model = \"body_table\"`)",
         "[aerodynamics]", BodyTableAerodynamics, "aerodynamics", "ap2-malz2019"),
        ("Tether", "[tether]", Tether, "tether", "ap2"),
        ("Ground station", "[ground_station]", GroundStation, "ground_station", "ap2"),
        ("Envelope", "[envelope]", Envelope, "envelope", "ap2"),
        ("Site", "[site]", Site, "site", "ap2"),
        ("Numerics", "[numerics]", Numerics, "numerics", "ap2"),
    ]
    out = ["# Configuration reference", "",
           "Generated from the schema by `python docs/generate.py` (a test fails where this page",
           "and the code differ). Every value is in SI units, angles in rad. A file may name a",
           "preset (`preset = \"ap2\"`) and change only some values; `name` and `description`",
           "are the configuration's own. The preset's column and its sources are those of the",
           "preset's file in `src/awesopt/config/presets/`; the short names of the sources are",
           "explained at its top and in [the references](../references.md).", ""]
    for title, table, cls, key, name in sections:
        values, sources = presets[name]
        out += [f"## {title}", "", f"`{table}`", "",
                f"| field | unit | meaning | type | allowed | default | `{name}` | source of the "
                "value |", "|---|---|---|---|---|---|---|---|",
                *_rows(cls, key, values.get(key, {}), sources), ""]
    return "\n".join(out)


# ----------------------------------------------------------------------------------------------
# The command line
# ----------------------------------------------------------------------------------------------

def _commands(parser, prefix: str = "awesopt"):
    """(command line, parser) of every command and subcommand, in the parser's order."""
    yield prefix, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _commands(sub, f"{prefix} {name}")


def _option(action) -> str:
    names = ", ".join(f"`{o}`" for o in action.option_strings) or f"`{action.metavar or action.dest}`"
    metavar = action.metavar
    if action.option_strings and action.nargs != 0 and not metavar:
        metavar = action.dest.upper()
    if action.choices and not isinstance(action, argparse._SubParsersAction):
        metavar = "{" + ",".join(str(c) for c in action.choices) + "}"
    if action.option_strings and metavar and action.nargs != 0:
        count = action.nargs if isinstance(action.nargs, int) else 1
        names += " " + " ".join([f"`{metavar}`"] * count) + (" ..." if action.nargs in ("+", "*") else "")
    default = action.default
    shown = "" if default in (None, False, argparse.SUPPRESS) or action.nargs == 0 else f"`{default}`"
    text = (action.help or "").replace("|", "\\|").replace("\n", " ")
    return f"| {names} | {text} | {shown} |"


def cli_reference() -> str:
    """The command-line page (Markdown): each command's description and options, in a table of
    its own (independent of the Python version's help layout)."""
    from awesopt.cli import parser as cli

    out = ["# Command-line reference", "",
           "Generated from the parser by `python docs/generate.py` (a test fails where a command",
           "or an option of the parser is not on this page). `awesopt COMMAND --help` prints the",
           "same; the default workers shown are those of a machine of two cores or more.", ""]
    machine = cli.DEFAULT_WORKERS
    cli.DEFAULT_WORKERS = 2                 # the page is the same on every machine
    try:
        commands = list(_commands(cli.build_parser()))
    finally:
        cli.DEFAULT_WORKERS = machine
    for line, parser in commands:
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        described = {}
        for sub in subs:
            described.update({c.dest: c.help for c in sub._choices_actions})
        out += [f"## `{line}`", ""]
        if parser.description:
            out += [parser.description, ""]
        rows = [_option(a) for a in parser._actions
                if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))]
        if rows:
            out += ["| argument | meaning | default |", "|---|---|---|", *rows, ""]
        if described:
            out += ["| command | what it does |", "|---|---|",
                    *(f"| `{line} {name}` | {text} |" for name, text in described.items()), ""]
    return "\n".join(out)


# ----------------------------------------------------------------------------------------------
# The outputs
# ----------------------------------------------------------------------------------------------

#: What each file of a results folder holds (a test fails where a kind's file has none).
FILES = {
    "power_curve.csv": "a row per wind speed: status, powers, cycle figures, family, provenance, "
                       "reason, the folder of its cycle (columns below)",
    "families.csv": "the optima of the family search: a row per cold start, with its features",
    "power_curve.awesio.yml": "the power curve in awesIO's current layout (AWESPA's "
                              "`calculate_aep` reads it), validated against awesIO's schema",
    "power_curve.awesio.npz": "the cycles' time histories that `power_curve.awesio.yml` names",
    "operational_constraints.awesio.yml": "the envelope and the wind envelope, in awesIO's layout",
    "summary.json": "the assessment in numbers: cut-in, rated, cut-out, points, families, the "
                    "yields per wind resource (keys below)",
    "assessment.png": "the power curve, the wind densities and the energy per bin",
    "power_curve.png": "the power curve alone",
    "report.html": "the report: summary, figures, families, the cycles as 3-D paths, every point, "
                   "the configuration (opens offline)",
    "plotly.min.js": "plotly.js, loaded by the reports' 3-D views (one copy a folder or study)",
    "config.toml": "the configuration the run solved (`--config config.toml` runs it again)",
    "manifest.json": "what made the folder: the command, the configuration's digest, every file "
                     "written, the versions, the date",
    "cycle.json": "one cycle's summary, status, checks and grid",
    "trajectory.csv": "one cycle's states, controls and outputs at the collocation times",
    "path.png": "the cycle's flight path",
    "timeseries.png": "the cycle's signals over time, with the envelope's bounds",
    "power_curve_quasi_steady.csv": "the quasi-steady estimate of the curve, a row per wind speed",
    "summary_quasi_steady.json": "the quasi-steady estimate's yields",
    "study.csv": "a row per case: the varied values, AEP and capacity factor per resource, rated "
                 "power and speed, cut-in, cut-out, points, run time",
    "study_aep.png": "the AEP of each case",
    "study_power_curves.png": "the power curves of the cases",
    "study.html": "the study's report, linking each case's report in `cases/`",
    "site.json": "a site's AEP, capacity factor and households: in total, by profile, by "
                 "direction and by wind speed",
    "power_curves.awesio.yml": "a site's power curves, one per wind profile, in awesIO's layout",
    "site.png": "each profile's shape and power curve, and the AEP by profile and direction",
    "validation.csv": "every check and error figure of a validation (section, name, value, unit, "
                      "bound, passed, note)",
    "validation.json": "the same, with the flight, its wind, the refit and the optimum's summary",
    "validation.html": "the validation's tables and figures (opens offline)",
    "refit.toml": "the configuration with the coefficients refitted to the flight (never a "
                  "preset)",
    "validation_tension.png": "measured and modelled tension over the flight, and the reel speed",
    "validation_loads.png": "force and moment per body axis: the model's against the implied",
    "validation_coefficients.png": "lift and drag coefficients against the angle of attack",
    "validation_prediction.png": "the prediction's error growth against a constant-velocity "
                                 "baseline",
    "validation_phase.png": "tension and reel speed over the cycle's phase: flight and optimum",
    "validation_paths.png": "the flown path and the optimum's in 3-D",
}


def outputs_reference() -> str:
    """The outputs page (Markdown)."""
    from awesopt.curve.power_curve import PowerCurve
    from awesopt.model.units import QUANTITIES
    from awesopt.outputs.folder import KIND_FILES, MANIFEST

    out = ["# Outputs reference", "",
           "Generated by `python docs/generate.py` from the results folders' own lists of files",
           "and the quantity registry (a test fails where a file or a column is not described).",
           "A run writes only into its `--out` folder; `cycles/w_10.00/` and so on hold each",
           "point's `cycle.json`, `trajectory.csv`, `path.png` and `timeseries.png`, `points/`",
           "the store of solved points (a cache), and a study's `cases/` each case's own",
           "assessment.", ""]
    for kind, names in KIND_FILES.items():
        out += [f"## `awesopt {kind}`" if kind not in ("site",) else
                "## `awesopt assess --wind-resource` (a site)", "",
                "| file | what it holds |", "|---|---|",
                *(f"| `{n}` | {FILES[n]} |" for n in names if n != MANIFEST),
                f"| `{MANIFEST}` | {FILES[MANIFEST]} |", ""]
    header = PowerCurve([], cycles={})._table()[0]
    described = {"status": "verified, unverified (converged, a check failed: not used), failed "
                           "or infeasible",
                 "strokes": "reel-out strokes per period", "winding": "winding number of the "
                 "pattern (0 a lemniscate, +-n n loops)", "family": "the family of the cycle "
                 "(the search's start it descends from)", "other_family": "the best other "
                 "family found at this speed", "iterations": "IPOPT iterations of the solve",
                 "source": "how the point was found (phase, warm or cold, from which speed)",
                 "reason": "why a point is not verified", "cycle": "the folder of its cycle"}
    out += ["## The columns of `power_curve.csv`", "", "| column | unit | meaning |",
            "|---|---|---|"]
    for column in header:
        name = next((q for q in QUANTITIES if column in (q, f"{q}_{QUANTITIES[q].unit_tag}")),
                    None)
        if name is not None:
            out.append(f"| `{column}` | {QUANTITIES[name].unit} | {QUANTITIES[name].description} |")
        else:
            out.append(f"| `{column}` | | {described[column]} |")
    from awesopt.energy.assessment import Assessment

    # the keys as this version writes them, of a folder in the tests' data read back
    folder = DOCS.parent / "tests" / "data" / "results-0.11.0"
    keys = list(Assessment.load(folder).summary().to_json())
    out += ["", "## The keys of `summary.json`", "",
            "Written by `awesopt.energy.summary.AssessmentSummary.to_json`, each with its unit in",
            "its name where it has one: " + ", ".join(f"`{k}`" for k in keys) + ".", ""]
    return "\n".join(out)


GENERATORS = {"configuration": configuration_reference, "cli": cli_reference,
              "outputs": outputs_reference}


def front_figure(path: Path = DOCS / "power-curve.png") -> Path:
    """The README's figure: the `ap2` power curve (``tests/data/ap2_power_curve_half_m_s.csv``,
    every verified point) beside the path of its optimal cycle at 10 m/s (the shipped seed)."""
    import csv

    import numpy as np
    from matplotlib.figure import Figure

    from awesopt.config import load_preset
    from awesopt.cycle.seeds import shipped_seeds

    rows = list(csv.DictReader(open(DOCS.parent / "tests" / "data" /
                                    "ap2_power_curve_half_m_s.csv")))
    w = [float(r["wind_speed_reference_m_s"]) for r in rows if r["status"] == "verified"]
    p = [float(r["average_power_electrical_W"]) / 1e3 for r in rows if r["status"] == "verified"]
    seed = shipped_seeds(load_preset("ap2")).neighbours(10.0)[0]
    x, y, z = (np.asarray(seed.states[n]) for n in ("p_x", "p_y", "p_z"))
    figure = Figure(figsize=(10, 3.8))
    curve = figure.add_subplot(1, 2, 1)
    curve.plot(w, p, "o-", ms=3, color="#1f77b4")
    curve.axhline(0, color="#999", lw=0.6)
    curve.set_xlabel("wind speed at 10 m [m/s]")
    curve.set_ylabel("electrical power [kW]")
    curve.set_title("ap2: the power curve, every point verified", fontsize=10)
    path3d = figure.add_subplot(1, 2, 2, projection="3d")
    reel = np.asarray(seed.states["reel_speed"]) > 0
    path3d.scatter(x, y, -z, c=np.where(reel, "#1f77b4", "#d62728"), s=4)
    path3d.plot(x, y, -z, color="#777", lw=0.6)
    path3d.set_title("its optimal cycle at 10 m/s (blue: reel-out)", fontsize=10)
    path3d.set_xlabel("x downwind [m]")
    path3d.set_ylabel("y [m]")
    path3d.set_zlabel("altitude [m]")
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    return path


def main(argv=None) -> int:
    args = argv if argv is not None else sys.argv[1:]
    if "--figure" in args:
        print(front_figure())
        return 0
    check = "--check" in args
    stale = []
    for name, generate in GENERATORS.items():
        text = generate() + "\n"
        path = PAGES[name]
        if check:
            if not path.is_file() or path.read_text() != text:
                stale.append(str(path))
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    if stale:
        print("stale (run python docs/generate.py): " + ", ".join(stale), file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
