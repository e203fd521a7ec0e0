"""A real site: one power curve per wind profile of an awesIO wind resource (ERA5 clusters, as
AWESPA writes them), every profile a case of a study on Dask, and the site's annual energy from
its probability matrix, in total, by profile, by direction and by wind speed.

Each profile is the configuration's system with the site's wind tabulated
(:mod:`awesopt.model.profile_table`) at the file's reference height: a curve's wind speed is the
file's reference wind speed. The first profile's curve is found by the family search, and
where the configuration's system is a preset's, from that preset's shipped curve beside it
(its seeds moved to the profile's wind, :func:`awesopt.cycle.seeds.moved_seeds`); the
others start from its verified cycles (the study's ``from_base``: a continuation in the wind's
shape, :meth:`awesopt.curve.sweep.Sweep.from_base`), with a family search beside it that carries
the first profile's optima, one warm solve a family (``families_from_base``: the shapes differ
by a few per cent, and a cold search cost each profile as much as its curve): where a point
fails, or where a carried family lands more than 0.5 % above the curve at its anchor, the
profile's own continuation runs too and the better is kept at each speed. The
adaptive grid is read for the site's wind-speed distribution over all profiles, within the
file's wind-speed range."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from awesopt.config import Configuration, replace
from awesopt.curve.grid import coarse_wind_speeds
from awesopt.energy.aep import HOUSEHOLD_ENERGY
from awesopt.energy.site import ProfileCurve, ProfiledResource, SiteYield, site_yield
from awesopt.study.result import StudyResult
from awesopt.study.spec import Case, Study

#: The study kind of a site's profiles.
KIND = "site"


def profile_configuration(configuration: Configuration, resource: ProfiledResource,
                          index: int) -> Configuration:
    """``configuration`` with the wind of profile ``index`` of ``resource`` tabulated at the
    resource's reference height (validated: one line naming what does not fit)."""
    profile = resource.profiles[index]
    return replace(configuration, name=f"{configuration.name}, profile {profile.id}",
                   site={"wind_profile": "table", "reference_height": resource.reference_height,
                         "profile_altitudes": [float(h) for h in profile.altitudes],
                         "profile_u": [float(u) for u in profile.u],
                         "profile_v": [float(v) for v in profile.v]})


def site_wind_speeds(resource: ProfiledResource) -> np.ndarray:
    """The first grid of each profile's curve: the coarse grid (1 m/s apart) within the file's
    wind-speed bins [m/s] (the infill adds its midpoints)."""
    low, high = float(resource.speed_edges[0]), float(resource.speed_edges[-1])
    grid = coarse_wind_speeds()
    inside = grid[(grid >= math.floor(low)) & (grid <= math.ceil(high))]
    return inside if inside.size >= 2 else grid


def site_study(configuration: Configuration, resource: ProfiledResource,
               wind_speeds=None) -> Study:
    """The study of a site: one case a profile, the first the base of the others' warm starts;
    its one resource the site's wind-speed distribution over all profiles; ``wind_speeds`` the
    first grid [m/s] (default :func:`site_wind_speeds`, adaptive)."""
    cases = tuple(Case(f"profile {p.id}", f"{i:02d}-profile-{p.id}", {"profile": p.id},
                       profile_configuration(configuration, resource, i))
                  for i, p in enumerate(resource.profiles))
    return Study(f"site {resource.name}", KIND, ("profile",), cases,
                 (resource.speed_resource(),), wind_speeds, from_base=True,
                 base_from_seeds=True, families_from_base=True)


@dataclass(frozen=True)
class SiteAssessment:
    """A site's profiles solved: the study of their curves, each profile's verified curve, and
    the site's annual energy (:class:`~awesopt.energy.site.SiteYield`)."""

    resource: ProfiledResource
    study: StudyResult
    curves: tuple[ProfileCurve, ...]
    energy: SiteYield

    @property
    def rated_power(self) -> float:
        """The highest power of any profile's curve [W]."""
        return max(float(np.max(c.power)) for c in self.curves)

    @property
    def capacity_factor(self) -> float:
        """The site's AEP over a year at :attr:`rated_power` [-]."""
        return self.energy.total / (8760 * 3600 * self.rated_power)

    def households(self, household_energy: float = HOUSEHOLD_ENERGY) -> float:
        """Households the site's AEP supplies, each using ``household_energy`` [J] a year."""
        return self.energy.total / household_energy


def site_assessment(result: StudyResult, resource: ProfiledResource) -> SiteAssessment:
    """The site's energy from a finished :func:`site_study` (every profile's curve verified at
    two speeds at least, as the study requires)."""
    by_key = {r.case.key: r for r in result.results}
    curves = []
    for i, case in enumerate(result.study.cases):
        w, p = by_key[case.key].assessment.power_curve.verified_curve()
        curves.append(ProfileCurve(resource.profiles[i].id, resource.weight(i), w, p))
    return SiteAssessment(resource, result, tuple(curves), site_yield(curves, resource))
