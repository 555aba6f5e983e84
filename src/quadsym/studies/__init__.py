"""Questions asked of many solves: the limit speed, design sweeps (here or on Dask),
optimisation, motor work and energy."""
