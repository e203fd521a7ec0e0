"""Studies: many configurations (one at a time, grids, scaling), run on Dask, resumable."""
