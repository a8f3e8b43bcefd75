"""Standard normal draws for the sensors sampled at every simulator sample, a block at a time.

``random.gauss`` costs about 0.7 us a draw, and the IMU takes twelve a sample (noise and bias
walk on six axes): a Python call per draw was most of the sensor suite's cost. ``NormalRows``
draws a block of rows at once (one row: one sample's draws, in the order they are used), has
the sensor turn the whole block into what it adds to its readings (scaled noise, a bias walk
summed) in a few NumPy calls, and hands out one row a sample as a list of Python floats.
NumPy's float64 products and running sums (``cumsum`` adds in order) are the ones the same
arithmetic in Python floats gives, and its generator's stream is the same however it is cut
into blocks, so the readings are those of drawing and adding one number at a time. Seeded from
the sensor's own generator, so a seed still gives the same readings.
"""

from __future__ import annotations

import random
from collections.abc import Callable

import numpy as np

BLOCK_ROWS = 512
"""Samples drawn at once: about five seconds of the IMU at 100 Hz, 6,144 draws."""


class NormalRows:
    """Rows of ``width`` N(0, 1) draws, from a NumPy generator seeded by ``rng``, each block of
    BLOCK_ROWS rows turned into the sensor's rows by ``rows_of`` (a (BLOCK_ROWS, width) array
    in, a list of rows out)."""

    __slots__ = ("_generator", "_width", "_rows_of", "_rows", "_next")

    def __init__(
        self, rng: random.Random, width: int, rows_of: Callable[[np.ndarray], list[list[float]]]
    ) -> None:
        self._generator = np.random.default_rng(rng.getrandbits(64))
        self._width = width
        self._rows_of = rows_of
        self._rows: list[list[float]] = []
        self._next = 0

    def __call__(self) -> list[float]:
        """The next sample's row."""
        i = self._next
        rows = self._rows
        if i == len(rows):
            rows = self._refill()
            i = 0
        self._next = i + 1
        return rows[i]

    def peek(self) -> list[float]:
        """The row the next call gives, without taking it."""
        if self._next == len(self._rows):
            self._refill()
        return self._rows[self._next]

    def _refill(self) -> list[list[float]]:
        self._rows = self._rows_of(self._generator.standard_normal((BLOCK_ROWS, self._width)))
        self._next = 0
        return self._rows
