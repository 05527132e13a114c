"""The numba flags every kernel uses, in one place.

Kernels are compiled once and cached on disk (``cache=True``) so a second process starts
in well under a second; ``NUMBA_CACHE_DIR`` moves the cache (tests point it at a temp dir).
"""

from numba import njit

#: Decorator for pixel kernels: nopython, cached, fastmath off (bit-exact coverage needs
#: IEEE arithmetic), error model numpy (no Python exceptions for division by zero).
kernel = njit(cache=True, nogil=True, error_model="numpy")
