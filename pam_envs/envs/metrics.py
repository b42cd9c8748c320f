"""Running aggregates for the papers' episode metrics, over worlds (cheap to update every step)."""

from __future__ import annotations

import numpy as np

AGGREGATES = ("mean", "var", "rms", "max", "min")


class RunningStats:
    """Count, mean, variance (Welford), RMS and extrema of one scalar stream per world.

    `add(values)` takes one value per world, shape (W,), or a subset with `where`; `reset(ids)`
    restarts those worlds. Every operation is elementwise over worlds, so world i's aggregates
    do not depend on the other worlds. `aggregates` names the ones kept (a subset of
    `AGGREGATES`; "var" needs "mean"): a stream that only needs its RMS skips the others' work at
    every step, with the same values for those it keeps; reading one not kept raises."""

    def __init__(self, worlds: int = 1, aggregates: tuple[str, ...] = AGGREGATES):
        unknown = set(aggregates) - set(AGGREGATES)
        if unknown or ("var" in aggregates and "mean" not in aggregates):
            raise ValueError(f"aggregates must be a subset of {AGGREGATES} ('var' needs 'mean'), got {aggregates}")
        self.worlds = int(worlds)
        self.aggregates = tuple(aggregates)
        self._mean, self._var, self._rms = ("mean" in aggregates), ("var" in aggregates), ("rms" in aggregates)
        self._max, self._min = ("max" in aggregates), ("min" in aggregates)
        self.count = np.zeros(worlds)
        self._means = np.zeros(worlds)
        self._m2 = np.zeros(worlds)
        self._sumsq = np.zeros(worlds)
        self._maxima = np.full(worlds, -np.inf)
        self._minima = np.full(worlds, np.inf)
        self._one = np.ones(worlds)  # same-shape operand of the count's increment
        self._counted = False  # every world's count >= 1 (then max(count, 1) is count, count > 0 all true)

    def reset(self, ids=None) -> None:
        ids = slice(None) if ids is None else ids
        for array, value in (
            (self.count, 0.0),
            (self._means, 0.0),
            (self._m2, 0.0),
            (self._sumsq, 0.0),
            (self._maxima, -np.inf),
            (self._minima, np.inf),
        ):
            array[ids] = value
        self._counted = False

    def add(self, values, where=None) -> None:
        """Add one value per world (W,); only where `where` (W,) is true, if given."""
        values = np.asarray(values, dtype=float)
        if where is None:
            add, multiply = np.add, np.multiply
            count = self.count
            add(count, self._one, out=count)
            if self._mean:
                mean = self._means
                delta = values - mean
                add(mean, np.divide(delta, count), out=mean)
                if self._var:
                    add(self._m2, multiply(delta, values - mean), out=self._m2)
            if self._rms:
                add(self._sumsq, multiply(values, values), out=self._sumsq)
            if self._max:
                np.maximum(self._maxima, values, out=self._maxima)
            if self._min:
                np.minimum(self._minima, values, out=self._minima)
            self._counted = count.shape == self._one.shape
            return
        self._counted = False
        count = self.count + where
        if self._mean:
            delta = np.where(where, values - self._means, 0.0)
            mean = self._means + delta / np.maximum(count, 1.0)
            if self._var:
                self._m2 += np.where(where, delta * (values - mean), 0.0)
            self._means = mean
        if self._rms:
            self._sumsq += np.where(where, values * values, 0.0)
        self.count = count
        if self._max:
            self._maxima = np.where(where, np.maximum(self._maxima, values), self._maxima)
        if self._min:
            self._minima = np.where(where, np.minimum(self._minima, values), self._minima)

    def _kept(self, name: str) -> None:
        if name not in self.aggregates:
            raise ValueError(f"this RunningStats keeps {self.aggregates}, not {name!r}: build it with {name!r}")

    mean = property(lambda self: self._read("mean", self._means), doc="(W,) the running means (kept: 'mean').")
    max = property(lambda self: self._read("max", self._maxima), doc="(W,) the running maxima (kept: 'max').")
    min = property(lambda self: self._read("min", self._minima), doc="(W,) the running minima (kept: 'min').")

    def _read(self, name: str, array: np.ndarray) -> np.ndarray:
        self._kept(name)
        return array

    @property
    def var(self) -> np.ndarray:
        self._kept("var")
        if self._counted:  # the same values as below: max(count, 1) == count and no world masked
            return self._m2 / self.count
        return np.where(self.count > 0, self._m2 / np.maximum(self.count, 1.0), 0.0)

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(self.var)

    @property
    def rms(self) -> np.ndarray:
        self._kept("rms")
        if self._counted:
            return np.sqrt(self._sumsq / self.count)
        return np.where(self.count > 0, np.sqrt(self._sumsq / np.maximum(self.count, 1.0)), 0.0)

    def max_or(self, default: float = 0.0) -> np.ndarray:
        self._kept("max")
        if self._counted:
            return self._maxima.copy()
        return np.where(self.count > 0, self._maxima, default)

    def min_or(self, default: float = 0.0) -> np.ndarray:
        self._kept("min")
        if self._counted:
            return self._minima.copy()
        return np.where(self.count > 0, self._minima, default)
