"""Which of two optima is better: the one rule of awesopt, for the starts at one wind speed
(:mod:`awesopt.cycle.multistart`) and for the candidates of a point of the curve
(:func:`awesopt.curve.candidates.best_of`)."""

from __future__ import annotations

#: A candidate's rank by its status: verified before converged-but-unverified before the rest.
RANKS = {"verified": 2, "unverified": 1}


def rank(status: str) -> int:
    """2 verified, 1 converged but unverified, 0 failed (or without a cycle)."""
    return RANKS.get(status, 0)


def replaces(rank_new: int, power_new: float, rank_best: int, power_best: float,
             margin: float) -> bool:
    """Whether a later candidate (its rank and average power [W]) replaces the best so far:
    it ranks higher, or it ranks the same (converged) with more power than the best's by more
    than the fraction ``margin`` [-]. Among equals the first stays: the order of the starts,
    not the noise of the solver, decides."""
    return rank_new > rank_best or (rank_new == rank_best > 0
                                    and power_new > power_best + margin * abs(power_best))


def best_index(ranks: list[int], powers: list[float], margin: float) -> int:
    """The index of the best of candidates given in order (:func:`replaces`)."""
    best = 0
    for i in range(1, len(ranks)):
        if replaces(ranks[i], powers[i], ranks[best], powers[best], margin):
            best = i
    return best
