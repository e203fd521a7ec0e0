"""The power curve: the sweep over wind speeds, its store of solved points, and the curve."""
