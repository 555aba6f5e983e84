"""From a robot and a gait to forces: the numba policy (``jit``), the compiled slider
laws, the leg kernels' inputs, reach checks, the solver and its loops, the batch
kernels for many designs, and ``solve`` with its ``Result``."""
