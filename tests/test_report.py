"""The HTML report (report.py): one self-contained file with the study's numbers."""

import base64

from awesopt.model.units import MWH
from awesopt.outputs.report import write_report

from stubs import stub_study

PNG = b"\x89PNG\r\n\x1a\n" + b"stand-in"


def test_the_report_holds_the_yields_the_points_and_the_figure_inline(tmp_path):
    study = stub_study()
    (tmp_path / "f.png").write_bytes(PNG)
    text = write_report(study, tmp_path / "r.html", tmp_path / "f.png")[0].read_text()
    assert f"<td>{study.yields[0].annual_energy / MWH:.1f}</td>" in text
    assert base64.b64encode(PNG).decode() in text                  # embedded, not linked
    assert text.count('<td class="">verified</td>') == 4                # the points table
    assert "3500 kWh per year" in text and "No energy yield" not in text


def test_a_report_without_yield_says_why(tmp_path):
    study = stub_study(fails=lambda w: w > 10, speeds=[10.0, 11.0])
    (tmp_path / "f.png").write_bytes(PNG)
    text = write_report(study, tmp_path / "r.html", tmp_path / "f.png", study.problem)[0].read_text()
    assert "No energy yield" in text and "1 of 2 wind speeds" in text


def test_the_report_shows_the_cycles_in_3d_offline_with_their_figures_and_the_configuration(
        tmp_path):
    import re

    from awesopt.outputs.report import shown_speeds
    from awesopt.outputs.write import write_assessment

    study = stub_study()                                      # 6, 8, 10, 12 m/s
    assert shown_speeds(study.power_curve) == [6.0, 10.0, 12.0]   # cut-in, 10, rated = cut-out
    write_assessment(study, tmp_path)
    text = (tmp_path / "report.html").read_text()
    assert text.count("Plotly.newPlot(") == 3                 # one 3-D view a shown speed
    # the library once, beside the page (a study's cases share one copy), nothing to fetch
    assert "* plotly.js v" not in text and text.count('<script src="plotly.min.js">') == 1
    assert "* plotly.js v" in (tmp_path / "plotly.min.js").read_text()
    assert not re.search(r'<script[^>]+src="http', text)      # nothing to fetch: opens offline
    assert (tmp_path / "report.html").stat().st_size < 1 << 20
    for w in (6, 10, 12):
        assert f"<h3>{w} m/s</h3>" in text
        assert f'alt="path.png at {w} m/s"' in text and f'alt="timeseries.png at {w} m/s"' in text
        assert f'src="cycles/w_{w:05.2f}/path.png"' in text
        assert (tmp_path / f"cycles/w_{w:05.2f}/path.png").stat().st_size > 0
        assert f"<code>cycles/w_{w:05.2f}/</code>" in text
    for name in ('"reel-out"', '"reel-in"', '"tether"', '"ground station"', '"wind"',
                 '"aspectmode":"data"'):
        assert name in text, name
    assert re.search(r"written\s+20\d\d-\d\d-\d\d \d\d:\d\d UTC", text)
    assert "<h2>Configuration</h2>" in text
    assert f"name = &quot;{study.configuration.name}&quot;" in text       # config.toml, escaped


def test_the_report_renders_its_3d_views_in_a_real_browser_where_one_is_available(tmp_path):
    import shutil
    import subprocess

    import pytest

    from awesopt.outputs.write import write_assessment

    browser = next((b for b in ("chromium", "chromium-browser", "google-chrome")
                    if shutil.which(b)), None)
    if browser is None:
        pytest.skip("no headless browser on this machine (Debian: apt-get install chromium)")
    write_assessment(stub_study(), tmp_path)
    dom = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--dump-dom",
                          "--virtual-time-budget=8000", (tmp_path / "report.html").as_uri()],
                         capture_output=True, text=True, timeout=180).stdout
    # plotly ran (offline: the page fetched nothing) and drew each 3-D view with WebGL
    assert dom.count('class="plot-container plotly"') == 3
    assert dom.count('class="gl-container"') == 3
