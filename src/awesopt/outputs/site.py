"""A site assessment's outputs: the study of its profiles (``study.csv``, ``study.html`` with the
site's section, each profile's results in ``cases/<key>/``), ``site.json`` (the annual energy in
total, by profile, by direction and by wind speed) and ``power_curves.awesio.yml`` (one power
curve per profile in awesIO's current layout, which AWESPA's ``calculate_aep`` reads with the
site's own wind-resource file)."""

from __future__ import annotations

import base64
import html
import json
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import yaml
from scipy.interpolate import PchipInterpolator

from awesopt import __version__
from awesopt.energy.aep import HOUSEHOLD_ENERGY
from awesopt.files import write_atomically
from awesopt.model.units import KWH, MWH
from awesopt.outputs.plots import save_site_figure
from awesopt.outputs.write import STUDY_FILES, held, run_study_cases, study_files
from awesopt.study.site import KIND, SiteAssessment, site_assessment

#: The files of a site's run (beside its cases').
SITE_FILES = ["site.json", "power_curves.awesio.yml", "site.png"]


def site_record(site: SiteAssessment) -> dict:
    """``site.json``: the site's annual energy and its parts, SI units in the key names (and
    MWh beside them)."""
    energy, resource = site.energy, site.resource
    edges = lambda values: [float(v) for v in values]            # noqa: E731
    return {
        "awesopt_version": __version__,
        "wind_resource": resource.name,
        "reference_height_m": resource.reference_height,
        "annual_energy_J": energy.total, "annual_energy_MWh": energy.total / MWH,
        "rated_power_W": site.rated_power, "capacity_factor": site.capacity_factor,
        "households": site.households(), "household_energy_kWh": HOUSEHOLD_ENERGY / KWH,
        "by_profile": [{"profile_id": pid, "probability": resource.weight(i),
                        "annual_energy_MWh": e / MWH}
                       for i, (pid, e) in enumerate(energy.by_profile.items())],
        "by_direction": {"bin_edges_deg": edges(energy.direction_edges),
                         "annual_energy_MWh": edges(energy.by_direction / MWH)},
        "by_wind_speed": {"bin_edges_m_s": edges(energy.speed_edges),
                          "annual_energy_MWh": edges(energy.by_speed / MWH)},
    }


def _curve_at(curve, speeds: np.ndarray) -> tuple[list[float], list[bool]]:
    """A profile's curve at ``speeds`` [m/s]: its verified points, read between them as the AEP
    reads them (the shape-preserving cubic), and no power outside them; and which speeds lie
    within its verified range."""
    w, p = curve.wind_speeds, curve.power
    inside = (speeds >= w[0]) & (speeds <= w[-1])
    power = np.zeros(speeds.size)
    power[inside] = PchipInterpolator(w, p)(speeds[inside])
    return power.tolist(), inside.tolist()


def site_power_curves_document(site: SiteAssessment) -> dict:
    """The profiles' curves as one awesIO power-curve document (the current layout): the speeds
    of every profile's verified points together (each profile read between its own points as
    the AEP reads it, with no power outside them), and each profile's shape. The cycle-average
    electrical power only (AWESPA's ``electrical_power``): the mechanical power and the timing
    of each point are in the profile's own ``power_curve.awesio.yml`` in ``cases/``."""
    resource = site.resource
    speeds = np.unique(np.concatenate([c.wind_speeds for c in site.curves]))
    entries = []
    for profile, curve in zip(resource.profiles, site.curves):
        power, inside = _curve_at(curve, speeds)
        entries.append({
            "profile_id": profile.id, "probability_weight": curve.probability_weight,
            "wind_profile": {"u_normalized": [float(u) for u in profile.u],
                             "v_normalized": [float(v) for v in profile.v]},
            "wind_speed_data": [{"wind_speed": float(w), "successful": ok,
                                 "performance": {"electrical_power": {"average_cycle_power": p}}}
                                for w, p, ok in zip(speeds, power, inside)]})
    configuration = site.study.study.cases[0].configuration
    return {
        "metadata": {
            "name": f"{configuration.name.rsplit(', profile', 1)[0]} power curves",
            "description": configuration.description,
            "note": ("Power-optimal periodic pumping cycles (6-DOF optimal control, awesopt), one "
                     "curve per wind profile: the verified points, read between them by the "
                     "shape-preserving cubic, no power outside them; electrical power, W."),
            "awesIO_version": "0.1.0", "schema": "power_curves_schema.yml",
            "time_created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "model_config": {"wing_area": configuration.system.aircraft.wing_area,
                             "wing_mass": configuration.system.aircraft.mass,
                             "nominal_electrical_power": site.rated_power,
                             "awesopt_version": __version__},
            "wind_resource": {"n_clusters": len(resource.profiles),
                              "reference_height": resource.reference_height,
                              "data_source": resource.name},
        },
        "altitudes": [float(h) for h in resource.profiles[0].altitudes],
        "reference_wind_speeds": [float(w) for w in speeds],
        "power_curves": entries,
    }


def site_section(site: SiteAssessment, figure: Path) -> str:
    """The site's section of ``study.html``: ``figure`` (:func:`~awesopt.outputs.plots.save_site_figure`)
    embedded, and the annual energy by profile, direction and wind speed."""
    energy, resource = site.energy, site.resource
    profiles = "".join(f"<tr><td>{pid}</td><td>{resource.weight(i):.4f}</td>"
                       f"<td>{e / MWH:.2f}</td></tr>"
                       for i, (pid, e) in enumerate(energy.by_profile.items()))
    d = energy.direction_edges
    directions = "".join(f"<tr><td>{a:g}&ndash;{b:g}</td><td>{e / MWH:.2f}</td></tr>"
                         for a, b, e in zip(d[:-1], d[1:], energy.by_direction))
    s = energy.speed_edges
    speeds = "".join(f"<tr><td>{a:.2f}&ndash;{b:.2f}</td><td>{e / MWH:.3f}</td></tr>"
                     for a, b, e in zip(s[:-1], s[1:], energy.by_speed) if e != 0.0)
    return f"""<h2>The site: {html.escape(resource.name)}</h2>
<p>Annual energy {energy.total / MWH:.2f} MWh ({site.households():.0f} households of
{HOUSEHOLD_ENERGY / KWH:g} kWh a year), capacity factor {100 * site.capacity_factor:.1f} %
at the highest power of any profile's curve ({site.rated_power / 1e3:.2f} kW); each profile's
curve read over its own wind-speed distribution in each direction (reference height
{resource.reference_height:g} m).</p>
<img alt="the site's profiles, power curves and contributions" style="max-width:100%"
 src="data:image/png;base64,{base64.b64encode(figure.read_bytes()).decode()}">
<table><tr><th>profile</th><th>probability</th><th>AEP [MWh]</th></tr>{profiles}</table>
<table><tr><th>direction [deg]</th><th>AEP [MWh]</th></tr>{directions}</table>
<table><tr><th>wind speed [m/s]</th><th>AEP [MWh]</th></tr>{speeds}</table>"""


def run_site(study, resource, out, **options) -> SiteAssessment:
    """A site's study (:func:`awesopt.study.site.site_study`) run into ``out`` (each profile's
    outputs as it finishes, :func:`awesopt.outputs.write.run_study_cases`), then the site's:
    :data:`SITE_FILES` and the study's own with the site's section. Raises
    :class:`~awesopt.study.result.StudyIncomplete` as a study does (the profiles that finished
    are written)."""
    with held(out, KIND, study.cases[0].configuration) as folder:
        result = run_study_cases(study, folder, **options)
        site = site_assessment(result, resource)
        folder.claim(STUDY_FILES + SITE_FILES)
        root = folder.path
        figure = save_site_figure(site, root / "site.png")
        written = [figure, *study_files(result, root, site_section(site, figure))]
        written += [write_atomically(root / "site.json",
                                     json.dumps(site_record(site), indent=2) + "\n"),
                    write_atomically(root / "power_curves.awesio.yml",
                                     yaml.safe_dump(site_power_curves_document(site),
                                                    sort_keys=False))]
        written.append(folder.finish(written))
    return site
