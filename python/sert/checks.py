"""Checks of the arguments the sert package's functions take, made before anything reaches
the C++ module: each bad value is a ValueError with one line naming the argument, the value
and what was expected, as the command line words it. Without them an argument took a value
it did not mean (num_envs=2.7 truncated to 2, seed="7" parsed) or failed in pybind11 with a
multi-line TypeError."""

import os

import numpy as np

# The command line's seed range (core/text.h ParseSeed): a seed past 2^63 - 1 could not be
# replayed with `sert simulate --seed`.
MAX_SEED = 2**63 - 1


def integer(name, value, lo, hi):
    """An int (or numpy integer, not a bool, float or str) in [lo, hi], as an int."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or \
            not lo <= value <= hi:
        raise ValueError(f"{name} = {value!r}: expected an integer in {lo}..{hi}")
    return int(value)


def number(name, value, lo, hi, allow_none=False):
    """A finite real (int or float, not a bool or str; or None where allowed) in [lo, hi], as
    a float."""
    if value is None and allow_none:
        return None
    if isinstance(value, (bool, np.bool_)) or \
            not isinstance(value, (int, float, np.integer, np.floating)) or \
            not np.isfinite(value) or not lo <= value <= hi:
        raise ValueError(f"{name} = {value!r}: expected a number in {lo:g}..{hi:g}")
    return float(value)


def seed(value, name="seed"):
    """A seed in 0..2^63 - 1, as `sert simulate --seed` takes it."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or \
            not 0 <= value <= MAX_SEED:
        raise ValueError(f"{name} = {value!r}: expected an integer in 0..2^63 - 1 "
                         "(as sert simulate --seed)")
    return int(value)


def text(name, value, allow_none=False):
    """A str (or None where allowed)."""
    if value is None and allow_none:
        return None
    if not isinstance(value, str):
        raise ValueError(f"{name} = {value!r}: expected a string")
    return value


def path(name, value, allow_none=False):
    """A str or os.PathLike (or None where allowed), as a str."""
    if value is None and allow_none:
        return None
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if not isinstance(value, str):
        raise ValueError(f"{name} = {value!r}: expected a path (str or os.PathLike)")
    return value


def flag(name, value):
    """A bool."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} = {value!r}: expected True or False")
    return bool(value)
