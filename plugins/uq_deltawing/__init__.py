"""uq_deltawing plugin package.

numba's cache of the compiled kernels goes to ``$UQCORE_CACHE_DIR/numba``
(:mod:`uqcore.cachedir`), not into this package's source folder: ``NUMBA_CACHE_DIR`` is
set here, before any module of the package imports numba, unless the user has set it.
"""

from uqcore.cachedir import default_env

default_env("NUMBA_CACHE_DIR", "numba")
