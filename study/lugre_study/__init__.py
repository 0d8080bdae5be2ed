"""Monte Carlo studies and parameter sweeps of the LuGre servo's closed loop.

A study spec (TOML) says which cases run, which parameters of either FMU are fixed, swept on a
grid or drawn from a distribution, the scenario and the figures of merit. The spec is checked
against the packaged FMUs' own descriptions before anything runs; the samples are drawn here,
each from its own seed; every sample runs in the project's Rust master (`lugre-servo
study-run`) on the packaged FMUs, either in one local process on all cores or on a Dask cluster.
"""
