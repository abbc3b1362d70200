"""Box and Discrete: gymnasium's when it can be imported, else small stand-ins with the
attributes and methods a PettingZoo user calls (shape, dtype, low/high or n, sample,
contains, seed)."""

import numpy as np

try:  # users of PettingZoo have gymnasium; Debian bookworm does not package it
    from gymnasium.spaces import Box, Discrete  # noqa: F401

    GYMNASIUM = True
except ImportError:
    GYMNASIUM = False

    class _Space:
        def __init__(self, shape, dtype, seed=None):
            self.shape = tuple(shape)
            self.dtype = np.dtype(dtype)
            self.seed(seed)

        def seed(self, seed=None):
            self.np_random = np.random.default_rng(seed)
            return [seed]

        def __contains__(self, x):
            return self.contains(x)

    class Box(_Space):
        def __init__(self, low, high, shape, dtype=np.float32, seed=None):
            super().__init__(shape, dtype, seed)
            self.low = np.full(self.shape, low, dtype=self.dtype)
            self.high = np.full(self.shape, high, dtype=self.dtype)

        def sample(self):
            return self.np_random.uniform(self.low, self.high, self.shape).astype(self.dtype)

        def contains(self, x):
            x = np.asarray(x)
            return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                    and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

        def __repr__(self):
            return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

        def __eq__(self, other):
            return (isinstance(other, Box) and self.shape == other.shape
                    and self.dtype == other.dtype and np.array_equal(self.low, other.low)
                    and np.array_equal(self.high, other.high))

    class Discrete(_Space):
        def __init__(self, n, seed=None):
            super().__init__((), np.int64, seed)
            self.n = int(n)
            self.start = 0

        def sample(self):
            return int(self.np_random.integers(self.n))

        def contains(self, x):
            if isinstance(x, (bool, np.bool_)):
                return False
            if isinstance(x, (int, np.integer)) or (
                    isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu"):
                return 0 <= int(x) < self.n
            return False

        def __repr__(self):
            return f"Discrete({self.n})"

        def __eq__(self, other):
            return isinstance(other, Discrete) and self.n == other.n
