"""examples/python/plot_naive_vs_ts.py writes its plot for a log and for a config."""

import os
import subprocess
import sys

import numpy as np

from eventlog import encoder_events, raw, write_log

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "examples", "python", "plot_naive_vs_ts.py")


def test_plots_a_log_and_a_config(tmp_path, plugin_path):
    ticks, counts, count0 = encoder_events(lambda t: np.sin(2 * np.pi * t), 1e6, 0, 500_000,
                                           400)
    log = tmp_path / "events.csv"
    write_log(log, raw(ticks, 0, 32), raw(counts, 1000, 32))
    env = dict(os.environ, EDGESTAMP_PLUGIN=plugin_path, MPLBACKEND="Agg")
    out = tmp_path / "plot.png"
    subprocess.run([sys.executable, SCRIPT, "--events", str(log), "--clock-hz", "1e6",
                    "--rate-hz", "1000", "--counts-per-rev", "400", "--initial-count",
                    str(1000 + count0), "--out", str(out)], env=env, check=True, timeout=120)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    config = tmp_path / "replay.yaml"
    config.write_text("card: {type: replay, events: events.csv, clock_hz: 1e6, rate_hz: 1000, "
                      f"counts_per_rev: 400, initial_count: {1000 + count0}}}\n"
                      "estimators:\n  - {name: n, type: naive_difference}\n")
    out2 = tmp_path / "plot2.png"
    subprocess.run([sys.executable, SCRIPT, str(config), "--out", str(out2)], env=env,
                   check=True, timeout=120)
    assert out2.stat().st_size > 1000
    bad = subprocess.run([sys.executable, SCRIPT, "--events", str(tmp_path / "none.csv"),
                          "--clock-hz", "1e6", "--rate-hz", "1000", "--counts-per-rev", "400"],
                         env=env, capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2
    assert bad.stderr.startswith("plot_naive_vs_ts: error: ") and "none.csv" in bad.stderr
