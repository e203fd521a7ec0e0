"""The model against a measured flight (``awesopt validate``): the data read and checked
(:mod:`~awesopt.validation.flight`), the forces and moments along it
(:mod:`~awesopt.validation.forces`), short-horizon prediction
(:mod:`~awesopt.validation.prediction`), and the flown cycle beside the optimum
(:mod:`~awesopt.validation.optimum`); :func:`validate` runs them all."""

from awesopt.validation.flight import Flight, read_flight
from awesopt.validation.metric import Metric
from awesopt.validation.validate import FlightValidation, validate

__all__ = ["Flight", "FlightValidation", "Metric", "read_flight", "validate"]
