"""The physics layer: variables, atmosphere, aerodynamics, tether, ground station and the
tethered aircraft's index-1 DAE (PC2017 sections II-III)."""
