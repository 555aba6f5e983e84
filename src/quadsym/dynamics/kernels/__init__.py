"""The compiled kernels of ``dynamics``, apart from their Python wrappers: slider laws,
the whole-robot equations, the friction splits of three and four feet down, the small
linear algebra they use, the block and point solvers with the loops over them and the
one dispatcher that picks a loop, the reach test, the motion grids, and the batch
kernels of design cases (the limit search and the sweep scalars).  Every function here
is compiled by numba under the policy of ``dynamics.jit``."""
