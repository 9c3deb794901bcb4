"""Compiled kernels (numba), one module per family; imported only through
:func:`eostool.eos.compiled.kernels`, never at eostool's import."""
