"""The Python API's defaults are the command line's: the same grid, workers, wind resources and
BLAS threads for `awesopt.assess(config)` as for `awesopt assess`, and for
`awesopt.power_curve(config)` as for `awesopt power-curve` (the sweep they hand over, captured)."""

import os

import numpy as np
import pytest

import awesopt
import awesopt.runtime
from awesopt.cli import main
from awesopt.energy import assessment

from stubs import CONFIG

REAL_DEFAULT_WORKERS = awesopt.runtime.default_workers    # before conftest's stand-in


class Captured(Exception):
    """Raised by the stand-in sweep once it has what it was handed."""


@pytest.fixture(autouse=True)
def the_real_default(monkeypatch):
    """This module tests the API's own default workers (conftest runs the others in one)."""
    from awesopt import runtime

    monkeypatch.setattr(runtime, "default_workers", REAL_DEFAULT_WORKERS)


@pytest.fixture
def handed(monkeypatch):
    calls = []

    def capture(configuration, wind_speeds=None, setup=None, **options):
        calls.append({"configuration": configuration, "wind_speeds": wind_speeds, **options,
                      "workers": setup.workers, "blas": os.environ.get("OMP_NUM_THREADS")})
        raise Captured

    monkeypatch.setattr(assessment, "sweep", capture)
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    return calls


def _errors_on(call, w=np.arange(1.0, 26.0), p=None):
    p = np.clip(1e3 * (w - 4) ** 2, -500, 10e3) if p is None else p
    return call["interval_errors"](w, p)


@pytest.mark.parametrize("command, api", [("assess", awesopt.assess),
                                          ("power-curve", awesopt.power_curve)])
def test_the_api_hands_the_sweep_what_the_command_line_does(tmp_path, handed, command, api,
                                                            monkeypatch):
    with pytest.raises(Captured):
        api(CONFIG)
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    config = tmp_path / "config.toml"
    config.write_text(awesopt.config.dumps(CONFIG))
    with pytest.raises(Captured):
        main([command, "--config", str(config), "--out", str(tmp_path / "out")])
    from_api, from_cli = handed
    assert from_api["configuration"] == from_cli["configuration"] == CONFIG
    assert from_api["wind_speeds"] is None and from_cli["wind_speeds"] is None   # adaptive
    assert from_api["workers"] in (None, from_cli["workers"])
    assert from_cli["workers"] == min(2, os.cpu_count() or 1)
    np.testing.assert_array_equal(_errors_on(from_api), _errors_on(from_cli))
    assert _errors_on(from_api).max() > 0                       # the IEC classes I and II
    assert from_cli["blas"] == "1"


def test_a_sweep_limits_the_blas_threads_and_takes_the_command_lines_workers(monkeypatch):
    from awesopt.curve import sweep as sweep_module

    seen = {}

    class Stop(Exception):
        pass

    def capture(configuration, wind_speeds, policy, setup, *rest):
        seen.update(workers=setup.workers, blas=os.environ.get("OMP_NUM_THREADS"))
        raise Stop

    monkeypatch.setattr(sweep_module, "Sweep", capture)
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    with pytest.raises(Stop):
        awesopt.sweep(CONFIG, [10.0])
    assert seen["workers"] == min(2, os.cpu_count() or 1) and seen["blas"] == "1"


def test_the_default_resources_are_the_command_lines_iec_classes():
    from awesopt.energy.wind_resource import DEFAULT_CLASSES

    names = [r.name for r in assessment.default_resources(CONFIG)]
    assert DEFAULT_CLASSES == ("I", "II")
    assert names == ["IEC class I (Rayleigh, mean 10 m/s)", "IEC class II (Rayleigh, mean 8.5 m/s)"]
