"""Layouts of the arrays packed for the compiled kernels, and the kernels' lane count.

Plain integers, no numba and no numpy: the workflow's resource model imports :data:`LANES`
without paying for the compiler. numba freezes these values into a kernel when it compiles
it, and its cache is keyed on the kernel's own source file only: after changing a value here,
delete ``qvm/solve/__pycache__/*.nbi`` and ``*.nbc``.
"""

__all__ = ["LANES"]

# runs advanced together by one core; 32 measured fastest on AVX2 (16: +8 %, 64: +15 %)
LANES = 32
