"""A bad replay log or card setting is refused by the package with the replay card's own
words: the CLI's line for the same log ends with the package's message."""

import subprocess

import pytest

import edgestamp

CASES = {
    "header": ("ticks,counts\n1,1\n", ":1: header is 'ticks,counts', expected 'ticks,count'"),
    "blank": ("ticks,count\n1,1\n\n2,2\n", ":3: blank line"),
    "fields": ("ticks,count\n1,1,1\n", ":2: 3 fields, expected 2"),
    "integer": ("ticks,count\n1,-1\n", ":2: field 2 '-1' is not an unsigned integer "
                                       "(column 'count')"),
    "width": ("ticks,count\n70000,1\n", ":2: field 'ticks' = 70000 does not fit in 16 bits"),
    "backwards": ("ticks,count\n5000,1\n4000,2\n",
                  ":3: ticks go backwards or jump by more than half the register range "
                  "(5000 to 4000)"),
    "truncated": ("ticks,count\n1,1\n2,", ":3: last line is truncated (no newline, last field "
                                          "empty)"),
    "empty": ("", ": file is empty"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_bad_log_is_refused_as_compare_refuses_it(case, tmp_path, cli_path, plugin_path):
    text, what = CASES[case]
    log = tmp_path / "events.csv"
    log.write_text(text)
    with pytest.raises(edgestamp.ReplayError) as e:
        edgestamp.Replay(str(log), clock_hz=1e6, rate_hz=1000, counts_per_rev=400,
                         timestamp_bits=16, counter_bits=16)
    message = str(e.value)
    assert message == str(log) + what
    config = tmp_path / "c.yaml"
    config.write_text(f"plugin: {plugin_path}\ncard: {{type: replay, events: {log}, "
                      "clock_hz: 1e6, rate_hz: 1000, counts_per_rev: 400, counter_bits: 16, "
                      "timestamp_bits: 16}\nestimators:\n  - {name: n, type: naive_difference}\n")
    run = subprocess.run([cli_path, "compare", str(config), "--no-plots", "--out",
                          str(tmp_path / "out")], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert run.stderr.strip().endswith(message), run.stderr


@pytest.mark.parametrize("settings, what", [
    ({"rate_hz": 0.0}, "card.rate_hz = 0: must be finite and > 0"),
    ({"rate_hz": 3000.0}, "card.clock_hz / card.rate_hz = 333.3333333333333: must be a whole "
                          "number (at least 1) of clock ticks per controller sample"),
    ({"counter_bits": 24}, "counter_bits = 24: must be 16, 32 or 64"),
    ({"initial_count": 70000, "counter_bits": 16}, "card.initial_count = 70000 does not fit in "
                                                   "16 bits"),
])
def test_bad_card_settings_name_the_key(tmp_path, settings, what):
    log = tmp_path / "events.csv"
    log.write_text("ticks,count\n10,1\n")
    args = dict(clock_hz=1e6, rate_hz=1000.0, counts_per_rev=400)
    args.update(settings)
    with pytest.raises(edgestamp.ReplayError) as e:
        edgestamp.Replay(str(log), **args)
    assert str(e.value) == what


def test_a_log_without_events_needs_samples(tmp_path):
    log = tmp_path / "events.csv"
    log.write_text("ticks,count\n")
    with pytest.raises(edgestamp.ReplayError, match="no events, so card.samples = 0"):
        edgestamp.Replay(str(log), clock_hz=1e6, rate_hz=1000, counts_per_rev=400)
    still = edgestamp.Replay(str(log), clock_hz=1e6, rate_hz=1000, counts_per_rev=400,
                             samples=5, initial_count=7)
    assert len(still) == 5 and still.stream.samples["sample_count"].tolist() == [7] * 5
