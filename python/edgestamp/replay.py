"""The replay card of `compare` in Python: a `ticks,count` log of raw registers, binned into
controller samples and unwrapped exactly as `edgestamp compare` does it, so an estimator run
here sees the very samples it sees there and gives the same doubles.

Ports, line by line: runtime/sim/src/replay_card.cpp (reading the log, binning events into
samples, the FIFO, the initial position), runtime/core/src/register_decoder.cpp (unwrapping
16/32/64-bit registers) and runtime/core/src/axis_chain.cpp (the position offset that puts
estimates in the card's frame). Python integers stand in for uint64/int64 with the same
modular arithmetic.
"""

import math
import os

import numpy as np

from . import _abi
from .stream import SampleStream

_U64 = 1 << 64


class ReplayError(ValueError):
    """A bad replay setting or log line: "card.KEY = V: what" or "PATH:LINE: what", the
    texts of the C++ replay card."""


def register_mask(bits):
    return (1 << bits) - 1


def sign_extend(raw, bits):
    """The low `bits` bits of `raw` as a two's-complement number of that width."""
    value = raw & register_mask(bits)
    return value - (1 << bits) if value >> (bits - 1) else value


def _int64(value):
    """A uint64 bit pattern (or any integer) read as int64, as static_cast does in C++20."""
    value %= _U64
    return value - _U64 if value >= 1 << 63 else value


def _number(value):
    """Shortest text of a double, whole numbers in plain digits (replay_card.cpp number())."""
    if math.isfinite(value) and abs(value) < 1e15 and value == math.trunc(value):
        return str(int(value))
    return repr(float(value))


def _escaped(text, limit=40):
    shown = "".join(c if " " <= c <= "~" else "\\x%02x" % ord(c) for c in text[:limit])
    return shown + ("..." if len(text) > limit else "")


def _check_width(name, bits):
    if bits not in (16, 32, 64):
        raise ReplayError(f"{name} = {bits}: must be 16, 32 or 64")


def read_event_log(path, timestamp_bits=32, counter_bits=32):
    """The raw registers of a replay log (`ticks,count`, unsigned, each within its width) as
    two uint64 arrays. Refuses what the C++ reader refuses, with its "PATH:LINE: what"."""
    path = os.fspath(path)
    header = "ticks,count"

    def fail(line, what):
        raise ReplayError(f"{path}:{line}: {what}" if line else f"{path}: {what}")

    try:
        with open(path, "rb") as f:
            data = f.read()
    except IsADirectoryError:
        fail(0, "cannot open: Is a directory")
    except OSError as e:
        fail(0, "cannot open: " + (e.strerror or str(e)))
    if not data:
        fail(0, "file is empty")
    text = data.decode("latin-1")
    lines = text.split("\n")
    terminated = text.endswith("\n")
    if terminated:
        lines.pop()
    first = lines[0][:-1] if lines[0].endswith("\r") else lines[0]
    if first != header:
        fail(1, f"header is '{_escaped(first)}', expected '{header}'")
    widths = (timestamp_bits, counter_bits)
    ticks = np.empty(len(lines) - 1, dtype=np.uint64)
    counts = np.empty(len(lines) - 1, dtype=np.uint64)
    for i, line in enumerate(lines[1:]):
        number = i + 2
        if line.endswith("\r"):
            line = line[:-1]
        if not line.strip(" \t"):
            fail(number, "blank line")
        fields = line.split(",")
        last = not terminated and i == len(lines) - 2
        if last and (len(fields) < 2 or (len(fields) == 2 and fields[1] == "")):
            fail(number, "last line is truncated (no newline and fewer fields)" if len(fields) < 2
                 else "last line is truncated (no newline, last field empty)")
        if len(fields) != 2:
            fail(number, f"{len(fields)} field{'' if len(fields) == 1 else 's'}, expected 2")
        for j, (field, name) in enumerate(zip(fields, ("ticks", "count"))):
            if not field or not (field.isascii() and field.isdigit()):
                fail(number, f"field {j + 1} '{_escaped(field)}' is not an unsigned integer "
                     f"(column '{name}')")
            value = int(field)
            if value >> widths[j]:
                fail(number, f"field '{name}' = {_escaped(field)} does not fit in "
                     f"{widths[j]} bits")
            (ticks if j == 0 else counts)[i] = value
    return ticks, counts


def read_truth(path):
    """A truth CSV (`t,position,velocity,acceleration`) as a dict of float64 arrays."""
    path = os.fspath(path)
    columns = ["t", "position", "velocity", "acceleration"]
    with open(path, encoding="utf-8") as f:
        first = f.readline().rstrip("\r\n")
        if first != ",".join(columns):
            raise ReplayError(f"{path}:1: header is '{_escaped(first)}', expected "
                              f"'{','.join(columns)}'")
        data = np.loadtxt(f, delimiter=",", dtype=np.float64, ndmin=2)
    if data.size == 0:
        data = np.zeros((0, 4))
    return {c: data[:, j].copy() for j, c in enumerate(columns)}


class Replay:
    """A replay card (compare's `card: {type: replay, ...}`) decoded into the estimator input
    compare feeds its estimators, sample for sample.

    `events` is the path of a `ticks,count` log or a pair of arrays of raw registers; the other
    arguments are the card keys of docs/compare.md with their defaults. After construction:
    `stream` (a SampleStream: the unwrapped samples and events), `t` (k / rate_hz),
    `position_offset_rad` (added to every estimate's position), `rad_per_count`,
    `events_lost` (dropped by fifo_depth) and, with `truth`, `truth` (dict of arrays)."""

    def __init__(self, events, clock_hz, rate_hz, counts_per_rev, counter_bits=32,
                 timestamp_bits=32, first_sample_ticks=0, initial_count=0,
                 initial_position_rad=0.0, samples=0, fifo_depth=0, truth=None):
        for key, value in (("clock_hz", clock_hz), ("rate_hz", rate_hz),
                           ("counts_per_rev", counts_per_rev)):
            if not (math.isfinite(value) and value > 0.0):
                raise ReplayError(f"card.{key} = {_number(value)}: must be finite and > 0")
        _check_width("counter_bits", counter_bits)
        _check_width("timestamp_bits", timestamp_bits)
        if not math.isfinite(initial_position_rad):
            raise ReplayError(f"card.initial_position_rad = {_number(initial_position_rad)}: "
                              "must be finite")
        for key, value, bits in (("first_sample_ticks", first_sample_ticks, timestamp_bits),
                                 ("initial_count", initial_count, counter_bits)):
            if value < 0 or value >> bits:
                raise ReplayError(f"card.{key} = {value} does not fit in {bits} bits")
        if fifo_depth < 0 or samples < 0:
            raise ReplayError("card.fifo_depth and card.samples must be >= 0")
        self.clock_hz = float(clock_hz)
        self.rate_hz = float(rate_hz)
        self.counts_per_rev = float(counts_per_rev)
        self.counter_bits = int(counter_bits)
        self.timestamp_bits = int(timestamp_bits)
        self.ticks_per_sample = self._ticks_per_sample()
        # As estimator_axis(): what every estimator of this card is created with.
        self.rad_per_count = 2.0 * math.pi / self.counts_per_rev

        if isinstance(events, (str, os.PathLike)):
            self.events_path = os.fspath(events)
            raw_ticks, raw_counts = read_event_log(events, timestamp_bits, counter_bits)
        else:
            self.events_path = None
            raw_ticks, raw_counts = (np.asarray(a, dtype=np.uint64) for a in events)
            for name, array, bits in (("ticks", raw_ticks, timestamp_bits),
                                      ("count", raw_counts, counter_bits)):
                if bits < 64 and np.any(array >> np.uint64(bits)):
                    i = int(np.flatnonzero(array >> np.uint64(bits))[0])
                    raise ReplayError(f"event {i}: {name} = {array[i]} does not fit in "
                                      f"{bits} bits")
        self._bin(raw_ticks.tolist(), raw_counts.tolist(), int(first_sample_ticks),
                  int(samples))
        self._decode(int(first_sample_ticks), int(initial_count), float(initial_position_rad),
                     int(fifo_depth))
        self.truth = None
        if truth is not None:
            self.truth = read_truth(truth) if isinstance(truth, (str, os.PathLike)) else truth
            n = len(self.truth["t"])
            if n < len(self.t):
                raise ReplayError(f"{os.fspath(truth)}: {n} row{'s' if n != 1 else ''}, but "
                                  f"{len(self.t)} samples are replayed")
            self.truth = {k: np.asarray(v)[:len(self.t)] for k, v in self.truth.items()}

    def _ticks_per_sample(self):
        ratio = self.clock_hz / self.rate_hz
        whole = math.floor(ratio)
        if ratio - whole >= 0.5:  # std::round: halves away from zero
            whole += 1
        if not math.isfinite(ratio) or whole < 1 or abs(ratio - whole) > 1e-9 * ratio:
            raise ReplayError(f"card.clock_hz / card.rate_hz = {_number(ratio)}: must be a "
                              "whole number (at least 1) of clock ticks per controller sample")
        if whole >= 2.0 ** self.timestamp_bits:
            raise ReplayError(f"card.clock_hz / card.rate_hz = {_number(whole)} ticks per "
                              f"sample: must be less than one wrap of the {self.timestamp_bits}"
                              "-bit time stamp register")
        return int(whole)

    def _where(self, i):
        return f"{self.events_path}:{i + 2}" if self.events_path else f"event {i}"

    def _bin(self, ticks, counts, first_sample_ticks, samples):
        """ReplayCard::read_events: each event's sample by its unwrapped time stamp."""
        bits = self.timestamp_bits
        mask = register_mask(bits)
        half_range = (mask >> 1) + 1
        period = self.ticks_per_sample
        self._raw = []  # (ticks, count, sample) of the events kept
        offset = 0
        last_sample = 0
        for i, (t, c) in enumerate(zip(ticks, counts)):
            if i == 0:
                offset = sign_extend(t - first_sample_ticks, bits)
            else:
                step = (t - ticks[i - 1]) & mask
                if step > half_range:
                    raise ReplayError(f"{self._where(i)}: ticks go backwards or jump by more "
                                      f"than half the register range ({ticks[i - 1]} to {t})")
                if step > (1 << 63) - 1 - offset:
                    raise ReplayError(f"{self._where(i)}: the log spans more than 2^63 ticks")
                offset += step
            # Sample k is at offset k * P and takes the events in ((k-1) P, k P].
            sample = -(-offset // period) if offset > 0 else 0
            last_sample = sample
            if samples == 0 or sample < samples:
                self._raw.append((t, c, sample))
        if samples:
            self.samples = samples
        elif not ticks:
            raise ReplayError(f"{self.events_path or 'the log'}: no events, so card.samples = "
                              "0 (replay through the last event) replays nothing; set "
                              "card.samples")
        else:
            self.samples = last_sample + 1

    def _decode(self, first_sample_ticks, initial_count, initial_position_rad, fifo_depth):
        """ReplayCard::next, RegisterDecoder::decode and AxisChain::update's offset."""
        cbits, tbits = self.counter_bits, self.timestamp_bits
        tmask = register_mask(tbits)
        raw = self._raw
        n = self.samples

        # The card's initial position: the configured one walked through sample 0's events.
        moved = 0
        previous = initial_count
        for t, c, k in raw:
            if k != 0:
                break
            moved += sign_extend(c - previous, cbits)
            previous = c
        self.initial_position_rad = (initial_position_rad + float(_int64(moved)) * 2.0 *
                                     math.pi / self.counts_per_rev)

        sample_ticks = np.empty(n, dtype=np.int64)
        sample_counts = np.empty(n, dtype=np.int64)
        overflow = np.zeros(n, dtype=np.uint64)
        starts = np.zeros(n + 1, dtype=np.int64)
        event_ticks = []
        event_counts = []
        count_raw = initial_count
        have_origin = False
        last_count_raw = last_count = 0
        last_sample_ticks_raw = last_sample_ticks = 0
        e = 0
        for k in range(n):
            end = e
            while end < len(raw) and raw[end][2] == k:
                end += 1
            arrived = end - e
            kept = min(arrived, fifo_depth) if fifo_depth > 0 else arrived
            batch = raw[end - kept:end]
            overflow[k] = arrived - kept
            if arrived:
                count_raw = raw[end - 1][1]
            e = end
            ticks_raw = (first_sample_ticks + k * self.ticks_per_sample) & tmask

            if not have_origin:
                first_count_raw = batch[0][1] if batch else count_raw
                last_count_raw = first_count_raw
                last_count = sign_extend(first_count_raw, cbits)
                last_sample_ticks_raw = ticks_raw
                last_sample_ticks = _int64(ticks_raw & tmask)
                have_origin = True
            unwrapped_ticks = (last_sample_ticks + ((ticks_raw - last_sample_ticks_raw) & tmask)) \
                % _U64
            for t, c, _ in batch:
                last_count = _int64(last_count + sign_extend(c - last_count_raw, cbits))
                last_count_raw = c
                age = (ticks_raw - t) & tmask
                event_ticks.append(_int64(unwrapped_ticks - age))
                event_counts.append(last_count)
            last_count = _int64(last_count + sign_extend(count_raw - last_count_raw, cbits))
            last_count_raw = count_raw
            last_sample_ticks_raw = ticks_raw
            last_sample_ticks = _int64(unwrapped_ticks)
            sample_ticks[k] = last_sample_ticks
            sample_counts[k] = last_count
            starts[k + 1] = len(event_ticks)

        self.events_lost = int(overflow.sum())
        self.t = np.arange(n, dtype=np.float64) / self.rate_hz  # k / rate_hz, one division
        events = np.zeros(len(event_ticks), dtype=_abi.EVENT_DTYPE)
        events["ticks"] = np.array(event_ticks, dtype=np.int64)
        events["count"] = np.array(event_counts, dtype=np.int64)
        self.stream = SampleStream(sample_ticks, sample_counts, events, starts, overflow,
                                   t=self.t)
        # AxisChain: the first sample's count is at the card's initial position.
        self.position_offset_rad = (self.initial_position_rad - float(sample_counts[0]) *
                                    self.rad_per_count) if n else 0.0

    def create(self, plugin, strategy, name=None, parameters=None, **kwargs):
        """An estimator of `plugin` for this card's axis (its clock and count size)."""
        return plugin.create(strategy, clock_hz=self.clock_hz, rad_per_count=self.rad_per_count,
                             name=name, parameters=parameters, **kwargs)

    def run(self, estimator):
        """The estimator over every sample, with the positions in the card's frame: for a new
        estimator (or one given a learned state), what compare writes to
        <scenario>/<estimator>.csv. It continues from the estimator's history; reset() first
        to reuse one."""
        return estimator.run_stream(self.stream, position_offset_rad=self.position_offset_rad)

    def __len__(self):
        return self.samples
