"""Published data shipped with awesopt.

- ``pc2017_fig8_power_curve.csv``: Fig. 8 (top) of Licitra et al., "Viability assessment of a rigid
  wing airborne wind energy pumping system", 21st International Conference on Process Control
  (PC 2017), doi:10.1109/PC.2017.7976256,
  digitized by hand (+-0.15 kW, +-0.1 m/s); used for comparison figures only.
- ``seeds/ap2.npz``: the verified optima of awesopt's own ``ap2`` curve (the record of
  ``benchmarks/power_curve.py --record``, 32 cycles of 40 x 4, 1 to 21 m/s), the starts of the
  single-cycle command for that system (:mod:`awesopt.cycle.seeds`); arrays only, no pickle.
"""

from importlib import resources

import numpy as np


def paper_power_curve() -> tuple[np.ndarray, np.ndarray]:
    """The reference paper's power curve: wind speed at 10 m [m/s], average electrical power [W]."""
    text = resources.files("awesopt.data").joinpath("pc2017_fig8_power_curve.csv").read_text()
    rows = [ln for ln in text.splitlines() if ln and not ln.startswith("#")][1:]
    data = np.array([[float(v) for v in ln.split(",")] for ln in rows])
    return data[:, 0], data[:, 1] * 1e3
