"""What the commands print: the rated power, the sweep's phases and families, the yields, the
profiles of a site, and awesopt's warnings as one line each."""

from __future__ import annotations

import sys
import warnings

from awesopt.errors import AwesoptWarning
from awesopt.model.units import MWH


def rated_power_text(curve) -> str:
    """The rated power said as what it is: the curve's maximum, where it lies, and where 99 % of
    it is first reached (the rated wind speed)."""
    return (f"maximum (rated) power {curve.rated_power / 1e3:.2f} kW at "
            f"{curve.peak_wind_speed:.1f} m/s, 99 % of it from {curve.rated_wind_speed:.1f} m/s")


def print_sweep(curve) -> None:
    """Seconds per phase of the sweep, and the families its search found."""
    meta = curve.meta
    print("sweep: " + ", ".join(f"{name} {seconds:.0f} s" for name, seconds in meta.phases_s.items())
          + f" ({meta.consistency_rounds} consistency rounds)")
    for row in meta.families:
        text = (f"{row.average_power_electrical / 1e3:6.2f} kW" if row.status == "verified"
                else f"{row.status:>9}")
        print(f"  family {row.family:<24} {text}, {row.strokes} stroke(s), winding "
              f"{row.winding:+d}, tether {row.tether_length_min:.0f}-"
              f"{row.tether_length_max:.0f} m; followed by {row.curve_points} points")


def print_yields(yields) -> None:
    print(f"{'wind resource':<52} {'AEP [MWh]':>10} {'+-interp.':>9} {'bins [MWh]':>10} "
          f"{'c_f [%]':>8} {'P_max [kW]':>10} {'households':>10}")
    for y in yields:
        print(f"{y.resource.name:<52} {y.annual_energy / MWH:10.2f} "
              f"{y.interpolation_error / MWH:9.2f} {y.annual_energy_bins / MWH:10.2f} "
              f"{100 * y.capacity_factor:8.1f} {y.rated_power / 1e3:10.2f} {int(y.households):10d}")


def print_profile_yields(result, resource) -> None:
    """The AEP of a site by profile and by direction (:class:`~awesopt.energy.site.SiteYield`)."""
    print(f"{'profile':<10} {'probability':>11} {'AEP [MWh]':>10}")
    for i, (profile, energy) in enumerate(result.by_profile.items()):
        print(f"{profile:<10} {resource.weight(i):11.4f} {energy / MWH:10.2f}")
    print(f"{'total':<10} {1.0:11.4f} {result.total / MWH:10.2f}")
    edges = result.direction_edges
    print("by direction [MWh]: " + ", ".join(
        f"{a:g}-{b:g} deg {e / MWH:.2f}" for a, b, e in zip(edges[:-1], edges[1:],
                                                           result.by_direction)))


def show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """awesopt's own warnings as one line each, ``awesopt: warning: ...``; others as usual."""
    if issubclass(category, AwesoptWarning):
        print(f"awesopt: warning: {message}", file=sys.stderr)
    else:
        _default_show_warning(message, category, filename, lineno, file, line)


_default_show_warning = warnings.showwarning
