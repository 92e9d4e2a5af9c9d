"""The arrays an estimator run goes through: decoded samples in, estimates out, both with
the C structs' layout so the plugin reads and writes them in place."""

import numpy as np

from . import _abi


class SampleStream:
    """Decoded input of an estimator: per sample its unwrapped instant and count, the events
    it takes (an index range into one array of edgestamp_event), the events the card dropped
    before them (overflow), and the sample flags. The form every run takes underneath."""

    def __init__(self, sample_ticks, sample_counts, events, starts, overflow, flags=0,
                 card_skip=0, t=None, events_after_last_sample=0):
        n = len(sample_ticks)
        self.events = np.ascontiguousarray(events, dtype=_abi.EVENT_DTYPE)
        self.starts = np.asarray(starts, dtype=np.int64)
        if len(self.starts) != n + 1 or self.starts[0] != 0 or \
                self.starts[-1] != len(self.events) or np.any(np.diff(self.starts) < 0):
            raise ValueError("starts must be n + 1 non-decreasing indices from 0 to the "
                             "number of events")
        counts = np.diff(self.starts)
        if n and counts.max(initial=0) > 0xFFFFFFFF:
            raise ValueError("a sample has more than 2^32 - 1 events")
        self.samples = np.zeros(n, dtype=_abi.SAMPLE_DTYPE)
        self.samples["sample_ticks"] = np.asarray(sample_ticks, dtype=np.int64)
        self.samples["sample_count"] = np.asarray(sample_counts, dtype=np.int64)
        self.samples["event_count"] = counts
        self.samples["overflow_count"] = np.minimum(np.asarray(overflow, dtype=np.uint64),
                                                    0xFFFFFFFF)
        self.samples["flags"] = flags
        self.samples["card_skip"] = card_skip
        self.t = t
        self.events_after_last_sample = int(events_after_last_sample)

    @classmethod
    def from_samples(cls, sample_ticks, sample_counts, event_ticks, event_counts, starts,
                     overflow, flags=0, card_skip=0):
        events = np.zeros(len(event_ticks), dtype=_abi.EVENT_DTYPE)
        events["ticks"] = event_ticks
        events["count"] = event_counts
        return cls(sample_ticks, sample_counts, events, starts, overflow, flags, card_skip)

    @classmethod
    def from_unwrapped(cls, ticks, counts, sample_ticks, sample_counts):
        ticks = np.asarray(ticks, dtype=np.int64)
        counts = np.asarray(counts, dtype=np.int64)
        sample_ticks = np.asarray(sample_ticks, dtype=np.int64)
        sample_counts = np.asarray(sample_counts, dtype=np.int64)
        if ticks.ndim != 1 or ticks.shape != counts.shape:
            raise ValueError(f"ticks and counts must be 1-D of one length "
                             f"(got {ticks.shape} and {counts.shape})")
        if sample_ticks.ndim != 1 or sample_ticks.shape != sample_counts.shape:
            raise ValueError(f"sample_ticks and sample_counts must be 1-D of one length "
                             f"(got {sample_ticks.shape} and {sample_counts.shape})")
        if np.any(np.diff(ticks) < 0):
            i = int(np.flatnonzero(np.diff(ticks) < 0)[0]) + 1
            raise ValueError(f"event {i}: ticks go backwards ({ticks[i - 1]} to {ticks[i]})")
        if np.any(np.diff(sample_ticks) <= 0):
            i = int(np.flatnonzero(np.diff(sample_ticks) <= 0)[0]) + 1
            raise ValueError(f"sample {i}: sample_ticks do not increase "
                             f"({sample_ticks[i - 1]} to {sample_ticks[i]})")
        # Sample k takes the events in (sample_ticks[k-1], sample_ticks[k]]: the first index
        # whose instant is at or after the event, exactly the replay card's rounding up.
        index = np.searchsorted(sample_ticks, ticks, side="left")
        used = int(np.searchsorted(index, len(sample_ticks), side="left"))
        starts = np.zeros(len(sample_ticks) + 1, dtype=np.int64)
        starts[1:] = np.searchsorted(index[:used], np.arange(len(sample_ticks)), side="right")
        return cls.from_samples(sample_ticks, sample_counts, ticks[:used], counts[:used], starts,
                                np.zeros(len(sample_ticks), dtype=np.uint32)).with_dropped(
                                    len(ticks) - used)

    def with_dropped(self, n):
        self.events_after_last_sample = int(n)
        return self

    def bind(self):
        """The sample structs with their event pointers set to this stream's event array."""
        base = self.events.ctypes.data
        self.samples["events"] = base + self.starts[:-1].astype(np.uint64) * \
            _abi.EVENT_DTYPE.itemsize
        return self.samples

    def __len__(self):
        return len(self.samples)


class Estimates:
    """An estimator's output, one entry per sample: `position`, `velocity`, `acceleration`
    (float64), `status`, `events_used`, `skip`, `events_rejected` (uint32), views of the
    structured array `array` (edgestamp_estimate's layout); `t` when the input had times."""

    def __init__(self, array, stream=None):
        self.array = array
        self.position = array["position"]
        self.velocity = array["velocity"]
        self.acceleration = array["acceleration"]
        self.status = array["status"]
        self.events_used = array["events_used"]
        self.skip = array["skip"]
        self.events_rejected = array["events_rejected"]
        self.t = None if stream is None else stream.t
        self.events_after_last_sample = 0 if stream is None else stream.events_after_last_sample

    def __len__(self):
        return len(self.array)

    def __getitem__(self, key):
        return self.array[key]

    def valid(self):
        """True where the estimate is flagged usable by a controller."""
        return (self.status & _abi.STATUS_VALID) != 0
