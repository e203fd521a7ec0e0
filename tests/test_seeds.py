"""Seeds of the single-cycle command (awesopt.cycle.seeds, issue 20): the shipped file is the
recorded curve's optima, it is used for its own system only, files round-trip exactly, a file
that is not a seed file is refused in one line, and a seeded start is one warm solve that keeps
its family."""

import dataclasses

import numpy as np
import pytest

from awesopt import load_preset
from awesopt.config import dump, replace
from awesopt.cycle.seeds import (
    Seeds,
    folder_seeds,
    numerics_key,
    read_seeds,
    shipped_seeds,
    system_key,
    write_seeds,
)
from awesopt.errors import InputError
from awesopt.model.variables import CONTROLS, STATES

AP2 = load_preset("ap2")


@pytest.fixture(scope="module")
def shipped():
    seeds = shipped_seeds(AP2)
    assert seeds is not None
    return seeds


def test_the_shipped_seeds_are_the_recorded_curves_verified_optima(shipped):
    from test_cycle import _record_curve

    curve = _record_curve()
    assert sorted(curve) == list(shipped.wind_speeds)            # every verified point, 32
    for cycle in shipped.cycles:
        assert cycle.average_power == curve[cycle.wind_speed_reference]
        assert cycle.grid.intervals == AP2.numerics.intervals
        assert cycle.time[-1] == pytest.approx(cycle.period)
        # a start that holds eq. 23k at t = 0: |p| = l to the solver's tolerance
        p = np.array([cycle.states[n][0] for n in ("p_x", "p_y", "p_z")])
        assert np.linalg.norm(p) == pytest.approx(cycle.states["tether_length"][0], rel=1e-6)


def test_seeds_are_for_their_own_system_only(shipped):
    assert shipped.applies_to(AP2) and shipped.applies_to(AP2.system)
    # the numerics do not decide the system: another grid starts from the same seeds
    assert shipped_seeds(replace(AP2, numerics={"intervals": 60})) is not None
    heavier = replace(AP2, aircraft={"mass": AP2.system.aircraft.mass * 1.01})
    assert system_key(heavier) != system_key(AP2)
    assert shipped_seeds(heavier) is None
    assert shipped_seeds(load_preset("ap2-malz2019")) is None


def test_neighbours_are_the_seed_at_the_speed_or_the_nearest_on_each_side(shipped):
    def speeds(w):
        return [c.wind_speed_reference for c in shipped.neighbours(w)]

    assert speeds(10.0) == [10.0]
    assert speeds(10.3) == [10.0, 11.0]
    assert speeds(19.7) == [19.5, 20.0]
    assert speeds(0.5) == [1.0] and speeds(24.0) == [21.0]


def test_a_seed_file_round_trips_to_the_last_bit(shipped, tmp_path):
    path = write_seeds(shipped.cycles, AP2, tmp_path / "s.npz", "a test")
    again = read_seeds(path)
    assert again.source == "a test" and again.system == shipped.system
    for a, b in zip(shipped.cycles, again.cycles):
        assert a.wind_speed_reference == b.wind_speed_reference and a.period == b.period
        for n in STATES:
            np.testing.assert_array_equal(a.states[n], b.states[n])
        for n in CONTROLS:
            np.testing.assert_array_equal(a.controls[n], b.controls[n])
        np.testing.assert_array_equal(a.algebraic["lambda"], b.algebraic["lambda"])
        for x, y in zip(a.multipliers, b.multipliers):
            np.testing.assert_array_equal(x, y)
    assert again.numerics == shipped.numerics == numerics_key(AP2.numerics)
    # cycles without multipliers (read from disk): a file without them, read back so
    plain = read_seeds(write_seeds([dataclasses.replace(c, multipliers=None)
                                    for c in shipped.cycles], AP2, tmp_path / "p.npz", "plain"))
    assert plain.numerics == "" and all(c.multipliers is None for c in plain.cycles)


def test_a_seeds_multipliers_start_only_its_own_speed_on_its_own_numerics(shipped):
    from awesopt.config import Numerics

    # the shipped seeds keep IPOPT's multipliers of the record run, one per variable and
    # constraint of the default NLP (40 x 4: 4425 variables, 4824 constraints)
    lam_x, lam_g = shipped.cycles[0].multipliers
    assert (lam_x.size, lam_g.size) == (4425, 4824) and np.count_nonzero(lam_g) > 1000
    (at,) = shipped.starts(10.0, AP2.numerics)
    assert at.multipliers is not None and at.wind_speed_reference == 10.0
    assert all(c.multipliers is None for c in shipped.starts(10.3, AP2.numerics))  # 10 and 11
    other = dataclasses.replace(AP2.numerics, tolerance=1e-8)
    assert isinstance(other, Numerics) and shipped.starts(10.0, other)[0].multipliers is None
    assert shipped.neighbours(10.0)[0].multipliers is not None   # neighbours: as stored


def test_a_file_that_is_not_a_seed_file_is_refused_and_runs_nothing(tmp_path):
    text = tmp_path / "text.npz"
    text.write_text("not a zip")
    with pytest.raises(InputError, match="not a seed file"):
        read_seeds(text)
    # an object array would need pickle to load: refused without unpickling anything
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, format=np.array(1), states=np.array([object()], dtype=object))
    with pytest.raises(InputError, match="not a seed file"):
        read_seeds(pickled)
    other = tmp_path / "other.npz"
    np.savez(other, format=np.array(99))
    with pytest.raises(InputError, match="seed format 99"):
        read_seeds(other)


def test_a_results_folder_of_another_system_is_refused_by_name(tmp_path):
    with pytest.raises(InputError, match="no curve to start from"):
        folder_seeds(tmp_path, AP2)
    (tmp_path / "cycles").mkdir()
    dump(replace(AP2, tether={"diameter": 0.004}), tmp_path / "config.toml")
    with pytest.raises(InputError, match=r"another system \(\[tether\] differs"):
        folder_seeds(tmp_path, AP2)
    dump(AP2, tmp_path / "config.toml")
    with pytest.raises(InputError, match="no verified cycle"):
        folder_seeds(tmp_path, AP2)


def test_a_seeded_start_is_one_warm_solve_in_the_seeds_family():
    from stubs import FamilySolver

    from awesopt.cycle.multistart import best_start

    # two families: the seeds' (B, at 10 and 11 m/s) and the cold starts' (A), B 5 % better
    stub = FamilySolver(factor=lambda f, w: 1.05 if f == "B" else 1.0)
    b10, b11 = (stub.cold(w) for w in (10.0, 11.0))
    for seed in (b10, b11):
        seed.message = "B"                 # the stand-in keeps a warm start's family by message
    stub.calls.clear()
    seeds = Seeds(system_key(AP2), "a test", (b10, b11))
    best = best_start(stub, 10.4, seeds.neighbours(10.4))
    assert [c[1] for c in stub.calls] == ["B", "B"]               # two warm solves, no cold one
    assert best.guess == "seed 10 m/s" and best.average_power == pytest.approx(1.05 * 10400)
    assert list(best.others) == ["seed 11 m/s"]
    # beside the search: a cold start reaching the same power does not replace the seed's
    both = best_start(stub, 10.4, seeds.neighbours(10.4) + ["lemniscate"])
    assert both.guess == "seed 10 m/s" and set(both.others) == {"seed 11 m/s", "lemniscate"}
    # in two worker processes: the same answer
    two = best_start(stub, 10.4, seeds.neighbours(10.4), workers=2)
    assert (two.guess, two.average_power) == (best.guess, best.average_power)


def test_multipliers_that_do_not_fit_the_nlp_are_not_used():
    from types import SimpleNamespace

    from stubs import FamilySolver

    from awesopt.cycle.multistart import seeded

    # a seed file's multipliers are data: of another size than the NLP's (a file edited or of
    # another grid under the same numerics' name), the start is the primal point alone
    class Recording(FamilySolver):
        ocp = SimpleNamespace(n_variables=3, n_constraints=2)

        def warm(self, wind, start, fallback=True, multipliers=False, max_iterations=None):
            self.duals.append(multipliers)
            return super().warm(wind, start, fallback, multipliers, max_iterations)

    stub = Recording()
    stub.duals = []
    seed = stub.cold(10.0)
    fitting = dataclasses.replace(seed, multipliers=(np.zeros(3), np.zeros(2)))
    assert seeded(stub, 10.0, fitting).verified and stub.duals == [True]
    stub.duals.clear()
    other = dataclasses.replace(seed, multipliers=(np.zeros(4), np.zeros(2)))
    assert seeded(stub, 10.0, other).guess == "seed 10 m/s" and stub.duals == [False]
