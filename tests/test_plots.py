"""Figures (plots.py): built outside pyplot, labelled from the unit registry, values in the units
shown."""

from pathlib import Path

import numpy as np

from awesopt.model.units import MWH
from awesopt.outputs.plots import (
    plot_energy_per_bin,
    plot_path,
    plot_power_curve,
    save_assessment_figure,
    save_cycle_figures,
)

from stubs import STUDY_SPEEDS, FamilySolver, stub_study


def test_the_power_curve_is_drawn_in_kW_against_the_reference_wind_speed():
    ax = plot_power_curve(stub_study().power_curve, paper=False)
    assert ax.get_xlabel() == "wind speed at the reference height [m/s]"
    assert ax.get_ylabel() == "average electrical power [kW]"
    np.testing.assert_allclose(ax.lines[0].get_xdata(), STUDY_SPEEDS)
    np.testing.assert_allclose(ax.lines[0].get_ydata(), STUDY_SPEEDS)   # 1 kW per m/s


def test_the_energy_bars_sum_to_the_annual_energy():
    study = stub_study()
    resources = [y.resource for y in study.yields]
    ax = plot_energy_per_bin(study.power_curve, resources)
    heights = [sum(p.get_height() for p in c.patches) for c in ax.containers]
    # the bins cover the verified curve only: below the yield, which integrates beyond it no more
    for h, y in zip(heights, study.yields):
        assert 0 < h <= y.annual_energy / MWH + 1e-9


def test_figures_are_written_as_png(tmp_path):
    cycle = FamilySolver().cold(10.0)
    assert plot_path(cycle).name == "3d"
    files = save_cycle_figures(cycle, tmp_path)
    assert [f.name for f in files] == ["path.png", "timeseries.png"]
    files.append(save_assessment_figure(stub_study(), tmp_path / "a.png"))
    assert all(f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for f in files)


def test_the_power_curve_marks_cut_in_rated_and_cut_out_and_names_the_reference_height():
    curve = stub_study().power_curve
    ax = plot_power_curve(curve, paper=False, reference_height=10.0)
    assert ax.get_xlabel() == "wind speed at the reference height (10 m) [m/s]"
    # the stand-in's curve is rated where it ends: one mark there names both
    assert curve.rated_wind_speed == curve.cut_out == 12.0
    marks = {t.get_text() for t in ax.texts}
    assert marks == {f"cut-in {curve.cut_in:.1f}", "rated, cut-out 12.0"}
    vertical = sorted(line.get_xdata()[0] for line in ax.lines if line.get_linestyle() == ":")
    assert vertical == [curve.cut_in, 12.0]


def test_the_time_series_show_the_envelope_and_the_reel_out(solver, cycle10):
    from awesopt.outputs.plots import TIMESERIES, plot_timeseries

    env = solver.system.envelope
    axes = plot_timeseries(cycle10, envelope=env)
    panel = dict(zip(TIMESERIES, axes))
    dotted = {name: sorted(line.get_ydata()[0] for line in ax.lines if line.get_linestyle() == ":")
              for name, ax in panel.items()}
    assert dotted["tension"] == [env.tension_min / 1e3, env.tension_max / 1e3]       # in kN
    assert dotted["alpha"] == sorted(np.degrees([env.alpha_min, env.alpha_max]).tolist())
    assert dotted["altitude"] == [env.altitude_min] and dotted["power_electrical"] == []
    # the reel-out runs are shaded: together they last the cycle's reel-out time
    spans = [p for p in panel["tension"].patches]
    shaded = sum(p.get_width() for p in spans)
    assert shaded > 0 and abs(shaded - cycle10.summary.reel_out_time) < 0.1 * cycle10.period


def test_the_path_is_drawn_to_scale(cycle10):
    ax = plot_path(cycle10)
    x, y, h = (np.ptp(v) for v in (cycle10.states["p_x"], cycle10.states["p_y"],
                                    -cycle10.states["p_z"]))
    aspect = np.asarray(ax.get_box_aspect())
    np.testing.assert_allclose(aspect / aspect[0], np.array([x, y, h]) / x, rtol=1e-6)


def test_no_text_of_a_saved_figure_is_below_9_pt(tmp_path, monkeypatch):
    import matplotlib.text

    from awesopt.outputs import plots

    figures = []
    saver = plots._save
    monkeypatch.setattr(plots, "_save", lambda fig, path, **o: figures.append(fig) or saver(
        fig, path, **o))
    save_assessment_figure(stub_study(), tmp_path / "a.png")
    save_cycle_figures(FamilySolver().cold(10.0), tmp_path)
    sizes = [t.get_fontsize() for fig in figures for t in fig.findobj(matplotlib.text.Text)
             if t.get_text() and t.get_visible()]
    assert sizes and min(sizes) >= 9


def test_the_papers_curve_is_drawn_beside_the_papers_system_only(tmp_path, monkeypatch):
    import dataclasses

    from awesopt import load_preset
    from awesopt.outputs import plots

    drawn = {}
    save = plots._save
    monkeypatch.setattr(plots, "_save", lambda fig, path, **o: drawn.__setitem__(
        Path(path).name, fig) or save(fig, path, **o))
    study = stub_study()
    assert plots.is_paper_system(study.configuration.system)          # the ap2 preset's
    plots.save_assessment_figure(study, tmp_path / "paper.png")
    other = dataclasses.replace(study, configuration=load_preset("ap2-malz2019"))
    assert not plots.is_paper_system(other.configuration.system)
    plots.save_assessment_figure(other, tmp_path / "other.png")
    labels = {name: {line.get_label() for line in fig.axes[0].lines} for name, fig in drawn.items()}
    assert "PC2017 Fig. 8 (digitized)" in labels["paper.png"]
    assert "PC2017 Fig. 8 (digitized)" not in labels["other.png"]
