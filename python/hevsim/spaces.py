"""Observation and action spaces with the Gymnasium API's names (Box, Discrete), without Gymnasium."""
import numpy as np


class Space:
    def __init__(self, shape, dtype, seed=None):
        self.shape = shape
        self.dtype = np.dtype(dtype)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    @property
    def np_random(self):
        return self._rng


class Box(Space):
    """An array of shape ``low.shape`` with ``low <= x <= high`` element-wise."""

    def __init__(self, low, high, dtype=np.float64, seed=None, names=None):
        low = np.asarray(low, dtype=dtype)
        high = np.asarray(high, dtype=dtype)
        if low.shape != high.shape or np.any(low > high):
            raise ValueError("Box: low and high need the same shape and low <= high")
        super().__init__(low.shape, dtype, seed)
        self.low, self.high = low, high
        self.names = list(names) if names is not None else None  #: what each element is

    def sample(self):
        return self._rng.uniform(self.low, self.high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low}, {self.high}, {self.shape}, {self.dtype})"


class Discrete(Space):
    """The integers ``start .. start + n - 1``."""

    def __init__(self, n, seed=None, start=0):
        if n < 1:
            raise ValueError("Discrete needs n >= 1")
        super().__init__((), np.int64, seed)
        self.n, self.start = int(n), int(start)

    def sample(self):
        return int(self.start + self._rng.integers(self.n))

    def contains(self, x):
        try:
            i = int(x)
        except (TypeError, ValueError):
            return False
        return i == x and self.start <= i < self.start + self.n

    __contains__ = contains

    def __repr__(self):
        return f"Discrete({self.n})"
