"""The model held against a measured flight: every check of the data, the forces and moments,
the short-horizon prediction, the flown cycle beside the optimum and the envelope, as one
named result (:class:`FlightValidation`)."""

from __future__ import annotations

from dataclasses import dataclass

from awesopt.config import Configuration
from awesopt.errors import InputError
from awesopt.validation import forces, optimum, prediction
from awesopt.validation.checks import data_checks
from awesopt.validation.flight import Flight, read_flight
from awesopt.validation.metric import Metric

#: The sections of the table, in order.
SECTIONS = ("data", "forces", "prediction", "optimum", "envelope")

#: Mass of the aircraft the flight data belongs to [kg] (the AP2: Malz et al. 2019, Table 1).
AP2_MASS = 36.8


@dataclass(frozen=True)
class FlightValidation:
    """A configuration's model against a measured flight.

    Attributes
    ----------
    configuration : Configuration
    flight : Flight
    metrics : tuple of Metric
        Every check and error figure, by :data:`SECTIONS`.
    model, implied : forces.Loads
        The model's loads along the flight and those the motion implies.
    fits : tuple of forces.Refit
        The coefficients that carry the error, refitted.
    prediction : prediction.Prediction
    wind : optimum.FlightWind
    cycle : CycleResult or None
        The optimum at the flight's wind (None where not asked for).
    """

    configuration: Configuration
    flight: Flight
    metrics: tuple[Metric, ...]
    model: forces.Loads
    implied: forces.Loads
    fits: tuple[forces.Refit, ...]
    prediction: prediction.Prediction
    wind: optimum.FlightWind
    cycle: object | None

    def failed_checks(self) -> list[Metric]:
        """The checks of the data's reading that failed (a check of another section, such as an
        envelope bound the flight leaves, is a finding, not a failure)."""
        return [m for m in self.metrics if m.section == "data" and m.passed is False]

    def refitted(self) -> Configuration:
        """The configuration with the refitted coefficients (never a preset)."""
        return forces.refitted_configuration(self.configuration, list(self.fits))


def check_aircraft(configuration: Configuration, mass: float = AP2_MASS) -> None:
    """One line where the configuration's aircraft is not the one the flight data belongs to
    (the AP2, by its mass): the forces of another aircraft along this flight mean nothing."""
    m = configuration.system.aircraft.mass
    if abs(m - mass) > 0.01 * mass:
        raise InputError(f"the flight is the AP2's (mass {mass} kg); the configuration "
                         f"'{configuration.name}' has an aircraft of {m} kg: validate a "
                         "configuration of the AP2 (the ap2 presets)")


def validate(path, configuration: Configuration, solve_optimum: bool = True,
             workers: int = 1) -> FlightValidation:
    """Hold ``configuration``'s model against the measured flight in ``path``.

    Parameters
    ----------
    path : path or Flight
        The MAT file (:mod:`awesopt.validation.flight`), or the flight read from it.
    configuration : Configuration
        A configuration of the aircraft flown (the AP2).
    solve_optimum : bool
        Solve the power-optimal cycle at the flight's wind (tens of seconds from the shipped
        optima).
    workers : int
        Processes of the optimum's search, where it runs.

    Raises
    ------
    InputError
        The configuration is not the AP2's, or the file is not a usable flight (one line).
    """
    check_aircraft(configuration)
    flight = path if isinstance(path, Flight) else read_flight(path)
    rows = data_checks(flight)
    model = forces.model_loads(configuration, flight)
    implied = forces.implied_loads(configuration, flight)
    rows += forces.force_metrics(configuration, flight, model, implied)
    fits = forces.refit(configuration, flight, implied)
    rows += forces.refit_metrics(fits, flight)
    predicted = prediction.predict(configuration, flight)
    rows += prediction.prediction_metrics(predicted)
    wind = optimum.flight_wind(configuration, flight)
    cycle = optimum.optimum_at(configuration, wind, workers) if solve_optimum else None
    if cycle is not None and cycle.verified:
        rows += optimum.comparison_metrics(flight, wind, cycle)
    elif cycle is not None:
        rows.append(Metric("optimum", "optimum at the flight's wind", float("nan"), "-", None,
                           False, f"not verified ({cycle.status}: {cycle.message}); its numbers "
                                  "are not reported"))
    rows += optimum.envelope_metrics(configuration, flight)
    order = {s: i for i, s in enumerate(SECTIONS)}
    rows.sort(key=lambda m: order[m.section])
    return FlightValidation(configuration, flight, tuple(rows), model, implied, tuple(fits),
                            predicted, wind, cycle)


def validation_of(flight: Flight) -> str:
    """One line naming the flight: its file, samples, duration and the winch's delay."""
    return (f"{flight.source}: {flight.samples} samples on one clock, {flight.duration:.1f} s "
            f"cycle, winch delay {flight.delay.seconds:.2f} s removed")
