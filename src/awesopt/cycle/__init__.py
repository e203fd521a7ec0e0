"""One cycle: the solver at one wind speed, its result, verification and family."""
