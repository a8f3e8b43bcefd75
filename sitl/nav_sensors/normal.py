"""Standard normal draws for the sensors sampled at every simulator sample.

``random.gauss`` costs about 0.7 us a draw, and the IMU takes twelve a sample (noise and bias
walk on six axes): most of the sensor suite's cost on the lockstep hot path. NumPy draws a
block at once for a few nanoseconds each; ``StandardNormal`` hands them out one Python float at
a time. Seeded from the sensor's own generator, so a seed still gives the same readings.
"""

from __future__ import annotations

import random

import numpy as np

BLOCK = 4096
"""Draws made at once: 32 kB of floats, refilled every 341 samples of the IMU."""


class StandardNormal:
    """N(0, 1) draws, in order, from a NumPy generator seeded by ``rng``."""

    __slots__ = ("_generator", "_block", "_next")

    def __init__(self, rng: random.Random) -> None:
        self._generator = np.random.default_rng(rng.getrandbits(64))
        self._block: list[float] = []
        self._next = 0

    def __call__(self) -> float:
        i = self._next
        block = self._block
        if i == len(block):
            block = self._block = self._generator.standard_normal(BLOCK).tolist()
            i = 0
        self._next = i + 1
        return block[i]
