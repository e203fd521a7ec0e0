import math

import pytest

from awesopt import config as cfg
from awesopt.config import ConfigError


@pytest.mark.parametrize("name", ["ap2", "ap2-malz2019", "ap2-pc2017-fig8"])
def test_presets_load_and_round_trip_losslessly(name, tmp_path):
    original = cfg.load_preset(name)
    path = tmp_path / "c.toml"
    cfg.dump(original, path)
    assert cfg.load(path) == original
    assert cfg.loads(cfg.dumps(original)) == original


def test_preset_numbers_are_the_published_ones():
    ap2 = cfg.load_preset("ap2").system
    assert ap2.aircraft.mass == 36.8 and ap2.aircraft.wing_area == 3.0
    assert ap2.aircraft.inertia[0][2] == -0.47  # AP2.md: matrix entry -0.47 (Malz2019)
    assert ap2.tether.diameter == 0.0025 and ap2.ground_station.efficiency == 0.94
    assert math.degrees(ap2.envelope.alpha_max) == pytest.approx(22.0)
    assert ap2.site.roughness_length == 0.1 and ap2.site.reference_height == 10.0
    malz = cfg.load_preset("ap2-malz2019").system
    assert malz.aerodynamics.CZ.alpha == (-5.0676, 5.7736, 0.0)
    assert malz.aerodynamics.Cm.q == (-11.3022, -0.0026, 5.2885)
    assert malz.envelope.tension_max == 1800.0


def test_preset_file_cites_its_sources():
    text = cfg.preset_text("ap2")
    for source in ("PC2017", "Malz2019", "Ampyx2017", "Energy2019", "OCAM2019"):
        assert source in text


def test_override_file_changes_only_what_it_names():
    c = cfg.loads('preset = "ap2"\nname = "heavier"\n[aircraft]\nmass = 40.0\n')
    base = cfg.load_preset("ap2")
    assert c.system.aircraft.mass == 40.0
    assert c.system.aircraft.wing_area == base.system.aircraft.wing_area
    assert c.system.envelope == base.system.envelope
    assert c.name == "heavier"


def test_override_with_another_aerodynamic_model_replaces_the_section():
    table = cfg.preset_text("ap2-malz2019").split("[aerodynamics]", 1)[1].split("[tether]")[0]
    c = cfg.loads('preset = "ap2"\n[aerodynamics]' + table)
    assert c.system.aerodynamics == cfg.load_preset("ap2-malz2019").system.aerodynamics
    assert c.system.envelope == cfg.load_preset("ap2").system.envelope


def test_replace_validates():
    base = cfg.load_preset("ap2")
    assert cfg.replace(base, envelope={"tension_max": 4000.0}).system.envelope.tension_max == 4000.0
    with pytest.raises(ConfigError, match=r"envelope\.tension_max = -1\.0 \[N\]: allowed range is > 0"):
        cfg.replace(base, envelope={"tension_max": -1.0})


BAD = [
    ("[aircraft]\nmass = -36.8", r"aircraft\.mass = -36\.8 \[kg\]: allowed range is > 0"),
    ("[aircraft]\nwing_area = 0", r"aircraft\.wing_area = 0\.0 \[m\^2\]: allowed range is > 0"),
    ("[envelope]\nalpha_min = 0.5\nalpha_max = 0.2",
     r"envelope\.alpha_min = 0\.5 must be below alpha_max = 0\.2"),
    ("[envelope]\ntension_min = 6000.0", r"envelope\.tension_min = 6000\.0 must be below tension_max = 5000\.0"),
    ("[aircraft]\nmas = 3", r"aircraft\.mas: unknown key \(did you mean 'mass'\?\)"),
    ("[enveloppe]\nalpha_max = 0.2", r"enveloppe: unknown key \(did you mean 'envelope'\?\)"),
    ("[aircraft]\nmass = \"heavy\"", r"aircraft\.mass = 'heavy': expected a number, got str"),
    ("[numerics]\nintervals = 2.5", r"numerics\.intervals = 2\.5: expected an integer"),
    ("[numerics]\nintervals = 2", r"numerics\.intervals = 2: allowed range is >= 4 and <= 2000"),
    ("[ground_station]\nefficiency_model = \"magic\"",
     r"ground_station\.efficiency_model = 'magic': allowed values are 'constant', 'loss_map'"),
    ("[ground_station]\nefficiency = 1.2", r"ground_station\.efficiency = 1\.2: allowed range is > 0 and <= 1"),
    ("[aerodynamics]\nlift_coefficients = [1.0, 2.0]",
     r"aerodynamics\.lift_coefficients = \[1\.0, 2\.0\]: expected exactly 4 numbers, got 2"),
    ("[aerodynamics]\nmodel = \"vlm\"", r"aerodynamics\.model = 'vlm': allowed values are 'polynomial', 'body_table'"),
    ("[tether]\ninclude_weight = 1", r"tether\.include_weight = 1: expected true or false"),
    ("[aircraft]\ninertia_xz = 40.0", r"aircraft\.inertia_xz = 40\.0: the inertia matrix must be positive definite"),
    ("aircraft = 3", r"aircraft: expected a table"),
    ("[site]\nroughness_length = 20.0", r"site\.roughness_length = 20\.0 must be below reference_height"),
]


@pytest.mark.parametrize("text, message", BAD)
def test_bad_values_raise_one_clear_error(text, message):
    with pytest.raises(ConfigError, match=message):
        cfg.loads('preset = "ap2"\n' + text, source="my.toml")


def test_error_names_the_file():
    with pytest.raises(ConfigError, match=r"^my\.toml: aircraft\.mass"):
        cfg.loads('preset = "ap2"\n[aircraft]\nmass = -1', source="my.toml")


def test_malformed_file():
    with pytest.raises(ConfigError, match=r"my\.toml: not valid TOML"):
        cfg.loads("[aircraft\nmass = 3", source="my.toml")


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match=r"nope\.toml: cannot read the configuration \(No such file"):
        cfg.load(tmp_path / "nope.toml")


def test_missing_required_key():
    text = cfg.preset_text("ap2").replace("mass = 36.8", "")
    with pytest.raises(ConfigError, match=r"aircraft\.mass: missing required key"):
        cfg.loads(text)


def test_unknown_preset_suggests():
    with pytest.raises(ConfigError, match=r"preset 'ap3': unknown \(did you mean 'ap2'\?\)"):
        cfg.loads('preset = "ap3"')


def test_dataclasses_validate_when_built_directly():
    with pytest.raises(ConfigError, match=r"mass = -1\.0 \[kg\]: allowed range is > 0"):
        cfg.Aircraft(mass=-1.0, inertia_xx=1, inertia_yy=1, inertia_zz=1, inertia_xz=0,
                     wing_area=1, wing_span=1, chord=1)
    a = cfg.Aircraft(mass=1, inertia_xx=1, inertia_yy=1, inertia_zz=1, inertia_xz=0,
                     wing_area=1, wing_span=1, chord=1)
    assert isinstance(a.mass, float)


def test_override_sets_values_by_dotted_path_and_names_a_wrong_one():
    from awesopt.config import override, value_at

    base = cfg.load_preset("ap2")
    changed = override(base, {"envelope.tension_min": 75.0, "site.roughness_length": 0.05})
    assert (changed.system.envelope.tension_min, changed.system.site.roughness_length) == (75.0, 0.05)
    assert value_at(changed, "envelope.tension_min") == 75.0
    assert changed.system.aircraft == base.system.aircraft          # nothing else moved
    with pytest.raises(ConfigError, match=r"envelope.tension_mni: unknown field "
                       r"'envelope.tension_mni' \(did you mean 'tension_min'\?\)"):
        override(base, {"envelope.tension_mni": 75.0})
    with pytest.raises(ConfigError, match="envelope: is a table, not a value"):
        override(base, {"envelope": 1.0})
    with pytest.raises(ConfigError, match="tension_min"):
        override(base, {"envelope.tension_min": -1.0})               # validated like a file


def test_the_fig8_variant_is_ap2_with_its_fitted_reference_height_and_says_so():
    ap2, fig8 = cfg.to_dict(cfg.load_preset("ap2")), cfg.to_dict(cfg.load_preset("ap2-pc2017-fig8"))
    changed = {(k, f) for k in ap2 if isinstance(ap2[k], dict)
               for f in ap2[k] if ap2[k][f] != fig8[k][f]}
    assert changed == {("site", "reference_height")}
    assert fig8["site"]["reference_height"] == 43.9
    # eq. 1 maps the fitted wind scale k = 0.757 to that height: ln(10 / h_r) / ln(h / h_r) = k
    h_r = ap2["site"]["roughness_length"]
    assert math.log(10.0 / h_r) / math.log(43.9 / h_r) == pytest.approx(0.757, abs=5e-4)
    assert "fit" in fig8["description"] and "not a published parameter" in fig8["description"]
    assert "not a published parameter set" in cfg.preset_text("ap2-pc2017-fig8")

