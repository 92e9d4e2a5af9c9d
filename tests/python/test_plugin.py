"""Loading the plugin through its C ABI: listing, creating, running, learned state, and every
refusal with the very line the CLI prints for the same file or parameter."""

import os
import shutil
import subprocess

import numpy as np
import pytest

import edgestamp
from conftest import fixture_file


def cli_error(cli_path, *args):
    """The CLI's one-line error for a command, without its "edgestamp: error: " prefix."""
    run = subprocess.run([cli_path, *args], capture_output=True, text=True, timeout=60)
    assert run.returncode != 0
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("edgestamp: error: "), run.stderr
    return lines[0][len("edgestamp: error: "):]


def test_lists_the_strategies_and_parameters_as_edgestamp_plugins(plugin, cli_path):
    listing = subprocess.run([cli_path, "plugins", plugin.path], capture_output=True,
                             text=True, timeout=60, check=True).stdout
    assert plugin.abi_version == edgestamp.ABI_VERSION == 2
    assert f"  plugin  {plugin.name} {plugin.version}\n" in listing
    assert {"naive_difference", "time_stamping", "pll", "edge_time"} <= set(plugin.strategies)
    for strategy in plugin.strategies.values():
        assert f"\n{strategy.name}: {strategy.summary}\n" in listing
        for line in strategy.parameter_lines():
            assert "    " + line in listing
    assert "skip" in plugin.strategies["time_stamping"].parameter_keys()


def test_runs_over_numpy_arrays(plugin):
    # A constant 1000 counts/s: one event every 1000 ticks at 1 MHz, sampled every 1000 ticks
    # half-way between events.
    rad_per_count = 2 * np.pi / 400
    ticks = np.arange(1, 200) * 1000 - 500
    counts = np.arange(1, 200)
    sample_ticks = np.arange(0, 199) * 1000
    sample_counts = np.maximum(np.arange(0, 199), 0)
    ts = plugin.create("time_stamping", clock_hz=1e6, rad_per_count=rad_per_count, skip=0)
    est = ts.run(ticks, counts, sample_ticks, sample_counts)
    assert len(est) == 199 and est.events_after_last_sample == 1
    valid = est.valid()
    assert valid[-100:].all()
    np.testing.assert_allclose(est.velocity[-100:], 1000 * rad_per_count, rtol=1e-9)
    np.testing.assert_allclose(est.acceleration[-100:], 0.0, atol=1e-3)
    assert np.isfinite(est.position).all()
    # update() one sample at a time gives the same as run().
    again = plugin.create("time_stamping", clock_hz=1e6, rad_per_count=rad_per_count, skip=0)
    starts = np.searchsorted(ticks, sample_ticks, side="right")
    previous = 0
    for k in range(len(sample_ticks)):
        one = again.update(sample_ticks[k], sample_counts[k], ticks[previous:starts[k]],
                           counts[previous:starts[k]])
        previous = starts[k]
        assert one.velocity[0] == est.velocity[k] and one.status[0] == est.status[k]


def test_events_on_a_sample_instant_belong_to_that_sample():
    # Sample k takes (sample_ticks[k-1], sample_ticks[k]]: an event at 1000 is sample 1's,
    # one at 1001 sample 2's; everything up to sample 0's instant is sample 0's.
    s = edgestamp.SampleStream.from_unwrapped([-5, 0, 1000, 1001, 2000, 3001], [1, 2, 3, 4, 5, 6],
                                              [0, 1000, 2000], [2, 3, 5])
    assert s.starts.tolist() == [0, 2, 3, 5]
    assert s.samples["event_count"].tolist() == [2, 1, 2]
    assert s.events_after_last_sample == 1


def test_learned_state_round_trips(plugin):
    replay_axis = dict(clock_hz=1e6, counts_per_rev=400)
    cal = plugin.create("time_stamping", calibrate=True, **replay_axis)
    assert cal.get_state() == ""
    # Long constant-velocity strokes: the calibration learns from them.
    ticks = np.arange(1, 20001) * 250
    counts = np.arange(1, 20001)
    sample_ticks = np.arange(0, 5001) * 1000
    cal.run(ticks, counts, sample_ticks, np.minimum(sample_ticks // 250, 20000))
    state = cal.get_state()
    assert state
    fresh = plugin.create("time_stamping", calibrate=True, **replay_axis)
    fresh.set_state(state)
    assert fresh.get_state() == ""  # nothing learned since it was set
    with pytest.raises(edgestamp.EstimatorError) as refused:
        plugin.create("time_stamping", calibrate=True, **replay_axis).set_state("junk\n")
    assert "not an edge calibration file" in str(refused.value)
    naive = plugin.create("naive_difference", **replay_axis)
    with pytest.raises(edgestamp.EstimatorError):
        naive.set_state(state)


def test_an_unknown_strategy_names_what_the_plugin_offers(plugin):
    with pytest.raises(edgestamp.EstimatorError) as e:
        plugin.create("kalman", clock_hz=1e6, counts_per_rev=400, name="axis0")
    message = str(e.value)
    assert message.startswith("estimator 'axis0': unknown strategy 'kalman' (plugin ")
    for name in plugin.strategies:
        assert name in message


def test_a_bad_parameter_is_the_plugins_line_as_compare_prints_it(plugin, cli_path, tmp_path):
    with pytest.raises(edgestamp.EstimatorError) as e:
        plugin.create("time_stamping", clock_hz=1e6, counts_per_rev=400, name="ts", events=99)
    assert "key 'events'" in e.value.plugin_message and "\n" not in str(e.value)
    assert str(e.value) == "estimator 'ts' (time_stamping): " + e.value.plugin_message
    log = tmp_path / "e.csv"
    log.write_text("ticks,count\n10,1\n")
    config = tmp_path / "c.yaml"
    config.write_text(f"plugin: {plugin.path}\ncard: {{type: replay, events: {log}, "
                      "clock_hz: 1e6, rate_hz: 1000, counts_per_rev: 400}\n"
                      "estimators:\n  - {name: ts, type: time_stamping, events: 99}\n")
    assert cli_error(cli_path, "compare", str(config), "--no-plots", "--out",
                     str(tmp_path / "out")).endswith(str(e.value))
    with pytest.raises(edgestamp.EstimatorError, match="unknown key|not a number|allowed"):
        plugin.create("time_stamping", clock_hz=1e6, counts_per_rev=400, skip="sometimes")


def _bad_files(tmp_path, plugin_path):
    text = tmp_path / "notes.so"
    text.write_text("not a library\n")
    cut = tmp_path / "cut.so"
    with open(plugin_path, "rb") as f:
        cut.write_bytes(f.read()[:40])
    fifo = tmp_path / "fifo.so"
    os.mkfifo(fifo)
    return {
        "not a plugin": fixture_file("EDGESTAMP_TEST_NOT_A_PLUGIN",
                                     "libedgestamp_test_not_a_plugin.so"),
        "ABI 999": fixture_file("EDGESTAMP_TEST_WRONG_ABI", "libedgestamp_test_wrong_abi.so"),
        "ABI 1": fixture_file("EDGESTAMP_TEST_ABI1", "libedgestamp_test_abi1.so"),
        "missing": str(tmp_path / "missing.so"),
        "directory": str(tmp_path),
        "text": str(text),
        "cut": str(cut),
        "fifo": str(fifo),
    }


EXPECTED = {
    "not a plugin": "no symbol 'edgestamp_plugin_v2': not an edgestamp plugin",
    "ABI 999": "was built for edgestamp ABI 999, this host speaks ABI 2",
    "ABI 1": "was built for edgestamp ABI 1 (edgestamp_plugin_v1), this host speaks ABI 2",
    "missing": "no such file",
    "directory": "is a directory, not a shared library",
    "text": "not a loadable shared library: not an ELF file (14 bytes)",
    "cut": "not a loadable shared library: truncated: 40 bytes, shorter than an ELF header",
    "fifo": "not a loadable shared library: not a regular file (a FIFO, device or socket)",
}


@pytest.mark.parametrize("case", sorted(EXPECTED))
def test_a_refused_file_gives_the_clis_line(case, tmp_path, plugin_path, cli_path):
    path = _bad_files(tmp_path, plugin_path)[case]
    with pytest.raises(edgestamp.PluginError) as e:
        edgestamp.Plugin(path)
    message = str(e.value)
    assert message.startswith(f"plugin '{path}'") and "\n" not in message
    assert EXPECTED[case] in message
    assert cli_error(cli_path, "plugins", path) == message


def test_the_default_plugin_is_the_environments(plugin_path, monkeypatch, tmp_path):
    monkeypatch.setenv("EDGESTAMP_PLUGIN", plugin_path)
    assert edgestamp.Plugin().path == plugin_path
    # Without the variable: this source tree's build, or next to an edgestamp on PATH.
    monkeypatch.delenv("EDGESTAMP_PLUGIN")
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))
    prefix = tmp_path / "bin"
    prefix.mkdir()
    (tmp_path / "lib" / "edgestamp").mkdir(parents=True)
    shutil.copy(plugin_path, tmp_path / "lib" / "edgestamp" / edgestamp.plugin.PLUGIN_FILE)
    (prefix / "edgestamp").write_text("#!/bin/sh\n")
    (prefix / "edgestamp").chmod(0o755)
    found = edgestamp.default_plugin_path()
    in_tree = os.path.join(os.path.dirname(edgestamp.__file__), "..", "..", "build", "lib")
    if os.path.isfile(os.path.join(in_tree, edgestamp.plugin.PLUGIN_FILE)):
        assert os.path.samefile(os.path.dirname(found), in_tree)
    else:
        assert found == str(tmp_path / "lib" / "edgestamp" / edgestamp.plugin.PLUGIN_FILE)


def test_parameter_values_become_the_text_yaml_would_give():
    assert edgestamp.parameter_text(True) == "true"
    assert edgestamp.parameter_text(3) == "3"
    assert edgestamp.parameter_text(0.1) == "0.1"
    assert edgestamp.parameter_text(np.float64(1e-5)) == "1e-05"
    assert edgestamp.parameter_text("auto") == "auto"
    with pytest.raises(TypeError):
        edgestamp.parameter_text([1])


def test_a_struct_of_another_size_is_refused_naming_it(plugin_path, monkeypatch):
    # As if this package had been written against another plugin_abi.h: its edgestamp_sample
    # one byte longer than the plugin's.
    sizes = tuple((name, field, size + 1 if name == "edgestamp_sample" else size)
                  for name, field, size in edgestamp._abi.STRUCT_SIZES)
    monkeypatch.setattr(edgestamp._abi, "STRUCT_SIZES", sizes)
    with pytest.raises(edgestamp.PluginError) as e:
        edgestamp.Plugin(plugin_path)
    assert str(e.value) == (f"plugin '{plugin_path}': struct edgestamp_sample is 40 bytes in the "
                            "plugin but 41 bytes in this host (built against another "
                            "plugin_abi.h)")
