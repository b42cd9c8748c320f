"""Standard normal noise for W worlds, each world's numbers from its own generator.

A step path needs one row of normals per world per call (parameter drift, sensor noise), and a
world's rows must depend only on its own generator and on its number of calls since its reset,
never on W or on the other worlds (so world i of a batch equals a single env seeded alike).
Drawing from each generator at every call would loop over the worlds; `NormalBlocks` instead
refills a world's buffer with `block` rows at once, so its Python loop runs over the exhausted
worlds only, once every `block` calls. A numpy Generator fills an array element by element, so
world i's rows are the numbers of successive `rng.standard_normal(shape)` calls exactly.
"""

import numpy as np

from pam_envs.pneumatics.checks import count, generators, world_ids


class NormalBlocks:
    """Rows of standard normals of `shape` for each of `worlds` worlds, drawn in blocks.

    Args:
        worlds: W >= 1. shape: shape of one world's row (an int or a tuple).
        block: rows drawn at once from a world's generator, `rng.standard_normal((block, *shape))`.
    Every world must be `reset` with its generator before the first `next`.
    """

    def __init__(self, worlds: int, shape: int | tuple[int, ...], block: int = 256):
        self.worlds = count("worlds", worlds)
        self.shape = (shape,) if isinstance(shape, (int, np.integer)) else tuple(shape)
        self.block = count("block", block)
        self._rows = np.empty((self.worlds, self.block, *self.shape))
        self._used = np.full(self.worlds, self.block)  # rows of each buffer consumed (block: exhausted)
        self._calls_left = 0  # calls before some world's buffer is exhausted
        self._row: int | None = None  # the row every world is at, while they are all at the same one
        # (then `_used` is not advanced at every call: `_sync` writes it back)
        self._rngs: list[np.random.Generator | None] = [None] * self.worlds
        self._worlds = np.arange(self.worlds)

    def reset(self, ids: np.ndarray | None, rngs) -> None:
        """Give worlds `ids` (sorted ints, None: all) the generators `rngs` (one per world, kept by
        reference) and discard their buffered rows."""
        ids = world_ids(ids, self.worlds)
        rngs = generators(rngs, ids.size)
        self._sync()
        for i, rng in zip(ids, rngs):
            self._rngs[i] = rng
        self._used[ids] = self.block
        self._calls_left = 0

    def next(self, ids: np.ndarray | None = None) -> np.ndarray:
        """The next row of every world, shape (W, *shape); with `ids` (sorted ints), the next row
        of those worlds only, (len(ids), *shape), the others' streams untouched."""
        if ids is not None:
            ids = world_ids(ids, self.worlds)
            self._sync()
            self._refill(ids[self._used[ids] == self.block])
            rows = self._rows[ids, self._used[ids]]
            self._used[ids] += 1
            self._calls_left = 0
            return rows
        if self._calls_left == 0:
            self._sync()
            self._refill(np.flatnonzero(self._used == self.block))
            used = self._used
            self._calls_left = self.block - int(used.max())
            # worlds all at one row stay so until the next refill (every call advances them all)
            self._row = int(used[0]) if bool((used == used[0]).all()) else None
        if self._row is not None:  # the same numbers as the gather below, by a plain slice
            rows = self._rows[:, self._row].copy()
            self._row += 1
        else:
            rows = self._rows[self._worlds, self._used]
            self._used += 1
        self._calls_left -= 1
        return rows

    def _sync(self) -> None:
        """Write the common row back into `_used` (it lags while the worlds share one row)."""
        if self._row is not None:
            self._used[:] = self._row
            self._row = None

    def _refill(self, worlds: np.ndarray) -> None:
        for i in worlds:
            rng = self._rngs[i]
            if rng is None:
                raise RuntimeError(f"world {i} has no generator: reset(ids, rngs) it before next()")
            self._rows[i] = rng.standard_normal((self.block, *self.shape))
            self._used[i] = 0
