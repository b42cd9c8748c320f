"""Parameter validation shared by the pneumatics core: clear errors, never a silent NaN."""

from collections.abc import Sequence

import numpy as np


def as_array(name: str, value, n: int | None = None, *, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """`value` as a finite float array, broadcast (and copied) to shape (n,) when `n` is given,
    to `shape` when `shape` is given."""
    array = np.asarray(value, dtype=float)
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite, got {value!r}")
    if n is not None or shape is not None:
        try:
            target = (int(n),) if shape is None else tuple(shape)  # type: ignore[arg-type]
            array = np.broadcast_to(array, target).copy()
        except ValueError:
            expected = f"have shape ({n},)" if shape is None else f"broadcast to shape {shape}"
            raise ValueError(f"{name} must be a scalar or {expected}, got shape {array.shape}") from None
    return array


def in_range(
    name: str,
    value,
    low: float = -np.inf,
    high: float = np.inf,
    *,
    n: int | None = None,
    shape: tuple[int, ...] | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> np.ndarray:
    """`value` as an array, ValueError naming `name` and the allowed range if any entry is outside."""
    array = np.asarray(value, dtype=float)
    if array.size:  # fast path: two reductions prove every entry finite and in range
        lo, hi = np.minimum.reduce(array, axis=None), np.maximum.reduce(array, axis=None)
        if (
            (lo > low if low_open else lo >= low)
            and (hi < high if high_open else hi <= high)
            and -np.inf < lo
            and hi < np.inf
        ):
            return array if n is None and shape is None else as_array(name, array, n, shape=shape)
    array = as_array(name, value, n, shape=shape)
    below = array <= low if low_open else array < low
    above = array >= high if high_open else array > high
    if np.any(below | above):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ValueError(f"{name} must lie in {interval}, got {value!r}")
    return array


def positive(name: str, value, *, n: int | None = None) -> np.ndarray:
    """`value` as an array of strictly positive entries."""
    return in_range(name, value, 0.0, np.inf, n=n, low_open=True)


def non_negative(name: str, value, *, n: int | None = None) -> np.ndarray:
    """`value` as an array of entries >= 0."""
    return in_range(name, value, 0.0, np.inf, n=n)


def count(name: str, value) -> int:
    """`value` as an int >= 1 (a number of muscles, worlds, elements...)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def per_world(values: np.ndarray, worlds: int) -> np.ndarray:
    """Per-muscle values (n,) copied into every world, shape (worlds, n): a parameter that domain
    randomization may set differently in each world."""
    return np.tile(values, (worlds, 1))


def world_copy(obj, names, worlds: int, n: int, constants=()):
    """A shallow copy of a stateless law whose per-muscle parameters `names` are copied into every
    world, shape (worlds, n), and whose `constants` (name, value) become (worlds, n) arrays: the
    bank's step then runs every elementwise operation on same-shape arrays (numpy's fast path),
    the same float operations on the same values as the (n,) law (bitwise the same results)."""
    copy = object.__new__(type(obj))
    copy.__dict__.update(obj.__dict__)
    shape = (worlds, n)
    for name in names:
        value = np.broadcast_to(getattr(obj, name), shape).copy()
        value.flags.writeable = False
        setattr(copy, name, value)
    for name, number in constants:
        value = np.full(shape, number)
        value.flags.writeable = False
        setattr(copy, name, value)
    return copy


def world_ids(ids, worlds: int) -> np.ndarray:
    """The worlds of a reset as an int array: None -> all `worlds`; else a sorted 1-D sequence of
    distinct world indices in [0, worlds)."""
    if ids is None:
        return np.arange(worlds)
    array = np.asarray(ids)
    if array.size == 0 and array.ndim == 1:
        return array.astype(int)
    if (
        array.ndim != 1
        or not np.issubdtype(array.dtype, np.integer)
        or array[0] < 0
        or array[-1] >= worlds
        or np.any(np.diff(array) <= 0)
    ):
        raise ValueError(
            f"ids must be None or a sorted 1-D array of distinct world indices in [0, {worlds - 1}], got {ids!r}"
        )
    return array


def generators(rngs, number: int) -> list[np.random.Generator]:
    """`rngs` as a list of `number` np.random.Generator, one per reset world."""
    if (
        isinstance(rngs, np.random.Generator)
        or not isinstance(rngs, Sequence)
        or len(rngs) != number
        or not all(isinstance(rng, np.random.Generator) for rng in rngs)
    ):
        raise ValueError(f"rngs must be a sequence of {number} np.random.Generator (one per reset world), got {rngs!r}")
    return list(rngs)


def first_bad_world(ok: np.ndarray) -> int | None:
    """Index of the world (axis 0) of the first False entry of `ok`, None if all are True."""
    return None if np.count_nonzero(ok) == ok.size else int(np.argwhere(~ok)[0, 0])
