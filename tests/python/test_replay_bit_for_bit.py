"""The Python package's estimates equal `edgestamp compare`'s on the same replay logs.

Three logs made here from analytic motion, each through another part of the register decoding:
16-bit registers that wrap within the run, a 32-bit card whose FIFO of depth 1 drops events
(overflow, EVENTS_LOST) with events before sample 0 and a log cut by card.samples, and 64-bit
registers starting just below their wrap. Every strategy of the plugin runs on each; compare
writes a trace per estimator and scenario, the package replays the same config.
"""

import math
import os
import subprocess

import numpy as np
import pytest

import edgestamp
from eventlog import encoder_events, raw, write_log, write_truth

CLOCK_HZ = 1e6
RATE_HZ = 1000.0
PERIOD = 1000  # ticks per sample

ESTIMATORS = """\
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts0, type: time_stamping}
  - {name: ts3, type: time_stamping, events: 5, order: 2, skip: 3}
  - {name: tsauto, type: time_stamping, skip: auto}
  - {name: tscal, type: time_stamping, calibrate: true}
  - {name: pll, type: pll, bandwidth_hz: 30, order: 3}
  - {name: edge, type: edge_time, timeout_s: 0.05}
"""


def _scenarios(folder):
    """(name, card YAML lines) of each scenario, writing its logs into `folder`."""
    out = []

    # 16-bit time stamps and counter that wrap: the first sample 536 ticks before a wrap, the
    # counter starting 36 counts below one.
    cpr = 400
    pos = lambda t: 2.0 * np.sin(2 * np.pi * 2.0 * t) + 0.3
    ticks, counts, count0 = encoder_events(pos, CLOCK_HZ, 0, 2_000_000, cpr)
    assert np.diff(ticks).max() < 32768  # the replay refuses longer gaps at 16 bits
    t0, c0 = 65000, 65500
    write_log(os.path.join(folder, "wrap16.csv"), raw(ticks, t0, 16), raw(counts, c0, 16))
    w = 2 * math.pi * 2.0
    write_truth(os.path.join(folder, "wrap16_truth.csv"), 2001, RATE_HZ,
                lambda t: 2.0 * math.sin(w * t) + 0.3, lambda t: 2.0 * w * math.cos(w * t),
                lambda t: -2.0 * w * w * math.sin(w * t))
    out.append(("wrap16", [
        "type: replay", f"events: {folder}/wrap16.csv", f"truth: {folder}/wrap16_truth.csv",
        "counter_bits: 16", "timestamp_bits: 16", f"counts_per_rev: {cpr}",
        f"first_sample_ticks: {t0}", f"initial_count: {(c0 + count0) & 0xFFFF}",
        "initial_position_rad: 0.3", "samples: 2001"]))

    # 32 bits, fast enough for several events per sample, a FIFO of one; events start 3 ms
    # before sample 0 and the replay stops at 1500 of the log's 1600 samples.
    pos = lambda t: 3.0 * np.sin(2 * np.pi * 3.0 * t) - 0.1 * t
    ticks, counts, count0 = encoder_events(pos, CLOCK_HZ, -3000, 1_600_000, cpr)
    t0, c0 = 2**32 - 300_000, 123
    write_log(os.path.join(folder, "fifo32.csv"), raw(ticks, t0, 32), raw(counts, c0, 32))
    out.append(("fifo32", [
        "type: replay", f"events: {folder}/fifo32.csv", "counter_bits: 32",
        "timestamp_bits: 32", f"counts_per_rev: {cpr}",
        f"first_sample_ticks: {t0}",  # the register at tick 0, sample 0's instant
        f"initial_count: {(c0 + count0) % 2**32}", "initial_position_rad: pi/4",
        "samples: 1500", "fifo_depth: 1"]))

    # 64 bits, both registers just below their wrap; a slow move with a standstill, then a
    # constant 2000 counts/s whose every other event lies exactly on a sample instant.
    cpr = 1000
    pos = lambda t: 2.0 * np.clip(t - 0.2, 0.0, 0.6) ** 2 - 0.05
    ticks, counts, count0 = encoder_events(pos, CLOCK_HZ, 0, 800_000, cpr)
    steady = np.arange(900_000, 1_400_001, 500, dtype=np.int64)
    ticks = np.concatenate([ticks, steady])
    counts = np.concatenate([counts, counts[-1] + np.arange(1, len(steady) + 1)])
    t0, c0 = 2**64 - 500_000, 2**64 - 40
    write_log(os.path.join(folder, "wide64.csv"), raw(ticks, t0, 64), raw(counts, c0, 64))
    out.append(("wide64", [
        "type: replay", f"events: {folder}/wide64.csv", "counter_bits: 64",
        "timestamp_bits: 64", f"counts_per_rev: {cpr}", f"first_sample_ticks: {t0}",
        f"initial_count: {(c0 + count0) % 2**64}", "samples: 1501"]))
    return out


@pytest.fixture(scope="module")
def compared(tmp_path_factory, cli_path, plugin_path):
    folder = str(tmp_path_factory.mktemp("replay"))
    scenarios = _scenarios(folder)
    lines = [f"plugin: {plugin_path}", "warmup_s: 0.1",
             "card: {type: replay, clock_hz: 1e6, rate_hz: 1000}", "scenarios:"]
    for name, card in scenarios:
        lines.append(f"  - name: {name}")
        lines.append("    card:")
        lines += [f"      {line}" for line in card]
    config = os.path.join(folder, "replay.yaml")
    with open(config, "w") as f:
        f.write("\n".join(lines) + "\n" + ESTIMATORS)
    out = os.path.join(folder, "out")
    run = subprocess.run([cli_path, "compare", config, "--no-plots", "--out", out],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    return config, out, [name for name, _ in scenarios]


def _python_runs(config_path, plugin, scenario):
    config = edgestamp.CompareConfig(config_path)
    replay = config.replay(scenario)
    runs = {}
    for name, estimator in config.create_estimators(lambda path: plugin, replay):
        runs[name] = replay.run(estimator)
    return replay, runs


def _trace_text(path):
    with open(path) as f:
        header = f.readline().rstrip("\n")
        assert header == "sample,t,position,velocity,acceleration,status,skip"
        return [line.rstrip("\n").split(",") for line in f]


# compare's number format for traces (runtime/compare/src/report_io.cpp exact()). Python's
# % formatting and glibc's printf both round the exact binary value correctly: same text.
def _compare_format(value):
    return "%.17g" % value


def test_every_trace_is_the_text_compare_writes(compared, plugin):
    config, out, scenarios = compared
    checked = 0
    for scenario in scenarios:
        replay, runs = _python_runs(config, plugin, scenario)
        for name, est in runs.items():
            rows = _trace_text(os.path.join(out, scenario, name + ".csv"))
            assert len(rows) == len(est) == len(replay.t), (scenario, name)
            for k, row in enumerate(rows):
                mine = [str(k), _compare_format(replay.t[k]), _compare_format(est.position[k]),
                        _compare_format(est.velocity[k]), _compare_format(est.acceleration[k]),
                        str(est.status[k]), str(est.skip[k])]
                assert row == mine, f"{scenario}/{name}.csv line {k + 2}"
                checked += 1
    assert checked == 7 * (2001 + 1500 + 1501)


def test_every_estimate_equals_compares_double_bit_for_bit(compared, plugin):
    config, out, scenarios = compared
    for scenario in scenarios:
        replay, runs = _python_runs(config, plugin, scenario)
        for name, est in runs.items():
            trace = edgestamp.read_trace(os.path.join(out, scenario, name + ".csv"))
            for column in ("t", "position", "velocity", "acceleration"):
                mine = replay.t if column == "t" else getattr(est, column)
                # Equal as bit patterns: also tells -0.0 from 0.0.
                assert np.array_equal(trace[column].view(np.uint64), mine.view(np.uint64)), \
                    f"{scenario}/{name}.csv: {column}"
            assert np.array_equal(trace["status"], est.status)
            assert np.array_equal(trace["skip"], est.skip)


def test_the_scenarios_exercise_what_they_are_for(compared, plugin):
    config, _, _ = compared
    cfg = edgestamp.CompareConfig(config)
    wrap16, fifo32, wide64 = (cfg.replay(s) for s in cfg.scenarios)
    # 16 bits: both registers wrap in the log, and the decoded values run on through it.
    raw_ticks, raw_counts = edgestamp.read_event_log(cfg.cards["wrap16"]["events"], 16, 16)
    assert np.any(np.diff(raw_ticks.astype(np.int64)) < 0)
    assert raw_counts.min() < 1000 and raw_counts.max() > 65000
    decoded = wrap16.stream
    assert decoded.samples["sample_ticks"][-1] - decoded.samples["sample_ticks"][0] == 2000 * PERIOD
    assert np.all(np.abs(np.diff(decoded.events["count"])) == 1)
    assert np.all(np.diff(decoded.events["ticks"]) > 0)
    # The FIFO dropped events, and the estimators were told.
    assert fifo32.events_lost > 100
    assert fifo32.stream.samples["overflow_count"].max() >= 1
    naive = fifo32.run(fifo32.create(plugin, "naive_difference"))
    lost = fifo32.stream.samples["overflow_count"] > 0
    assert np.all(naive.status[lost] & edgestamp.STATUS_EVENTS_LOST)
    assert len(fifo32) == 1500
    # 64 bits: the decoded ticks cross int64's sign (the registers' wrap) without an error.
    assert len(wide64) == 1501 and len(wide64.stream.events) > 50
    ticks = wide64.stream.samples["sample_ticks"]
    assert ticks[0] < 0 < ticks[-1] and np.all(np.diff(ticks) == PERIOD)
    on_instant = np.isin(wide64.stream.events["ticks"], ticks)
    assert on_instant.sum() > 400  # the binning's boundary case, many times


def test_the_unwrapped_form_bins_events_as_the_replay_card(compared, plugin):
    """run(ticks, counts, sample_ticks, sample_counts) on the decoded arrays gives what the
    replay gives (where no FIFO dropped anything: the unwrapped form has no FIFO)."""
    config, _, scenarios = compared
    cfg = edgestamp.CompareConfig(config)
    for scenario in ("wrap16", "wide64"):
        replay = cfg.replay(scenario)
        s = replay.stream
        for strategy, params in (("time_stamping", {"skip": 3}), ("pll", {}),
                                 ("naive_difference", {})):
            a = replay.run(replay.create(plugin, strategy, **params))
            b = replay.create(plugin, strategy, **params).run(
                s.events["ticks"], s.events["count"], s.samples["sample_ticks"],
                s.samples["sample_count"])
            assert b.events_after_last_sample == 0
            assert np.array_equal(a.position, b.position + replay.position_offset_rad)
            for column in ("velocity", "acceleration", "status", "skip", "events_used"):
                assert np.array_equal(getattr(a, column), getattr(b, column)), \
                    (scenario, strategy, column)
