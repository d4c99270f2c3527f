"""Second implementations kept as oracles: the numba kernels the compiled core replaced."""
