"""Replay logs for the tests, made from analytic motion: every count change of
floor(position / rad_per_count) on the tick grid is an event, written as the card's raw,
wrapping registers."""

import math

import numpy as np


def encoder_events(position, clock_hz, first_tick, last_tick, counts_per_rev):
    """(ticks, counts) of every count change in (first_tick, last_tick], unwrapped int64;
    `position(t_seconds)` in rad, vectorised."""
    ticks = np.arange(first_tick, last_tick + 1, dtype=np.int64)
    counts = np.floor(position(ticks / clock_hz) * counts_per_rev / (2 * math.pi)).astype(np.int64)
    changed = np.flatnonzero(np.diff(counts)) + 1
    return ticks[changed], counts[changed], int(counts[0])


def write_log(path, raw_ticks, raw_counts):
    with open(path, "w") as f:
        f.write("ticks,count\n")
        for t, c in zip(raw_ticks.tolist(), raw_counts.tolist()):
            f.write(f"{t},{c}\n")


def write_truth(path, samples, rate_hz, position, velocity, acceleration):
    with open(path, "w") as f:
        f.write("t,position,velocity,acceleration\n")
        for k in range(samples):
            t = k / rate_hz
            f.write(f"{t!r},{position(t)!r},{velocity(t)!r},{acceleration(t)!r}\n")


def raw(values, offset, bits):
    """Unwrapped values as a `bits`-wide register that read `offset` at 0."""
    mask = (1 << bits) - 1
    return np.array([(offset + int(v)) & mask for v in values.tolist()], dtype=np.uint64)
