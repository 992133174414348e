"""The student's random numbers come from numba's generator, not NumPy's: seeded inside the jitted kernel with a
32-bit seed. This module states that range without importing numba, so configs can check seeds cheaply."""

MAX_SEED = 2**32 - 1
"""Largest seed of numba's generator (the student's)."""
