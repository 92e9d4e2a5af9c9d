#!/usr/bin/python3
"""Naive differencing against time stamping on a recorded log, with the edgestamp package.

Usage (Debian's /usr/bin/python3 with python3-numpy and python3-matplotlib):

    # a recording of `edgestamp record` (its replay.yaml; needs python3-yaml):
    examples/python/plot_naive_vs_ts.py rec/replay.yaml [--scenario axis0] [--out plot.png]
    # or any replay log and the card's keys (docs/compare.md, "card: type: replay"):
    examples/python/plot_naive_vs_ts.py --events events.csv --clock-hz 20e6 --rate-hz 1000 \
        --counts-per-rev 400 [--counter-bits 32 --timestamp-bits 32 --first-sample-ticks 0 \
        --initial-count 0] [--truth truth.csv] [--skip 3] [--out plot.png]

The plugin is found as edgestamp.Plugin() finds it ($EDGESTAMP_PLUGIN, this tree's build/lib,
or next to the edgestamp on PATH) unless --plugin says. Velocity and acceleration of
naive_difference, time_stamping with skip 0 and with --skip (default 3), and the truth when the
log has one; without --out the plot opens in a window.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "python"))

import edgestamp  # noqa: E402


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("config", nargs="?", help="a compare configuration with replay cards")
    parser.add_argument("--scenario", help="its scenario (default: the first)")
    parser.add_argument("--events", help="a ticks,count replay log, instead of a config")
    parser.add_argument("--truth", help="with --events: its t,position,velocity,acceleration")
    parser.add_argument("--clock-hz", type=float)
    parser.add_argument("--rate-hz", type=float)
    parser.add_argument("--counts-per-rev", type=float)
    parser.add_argument("--counter-bits", type=int, default=32)
    parser.add_argument("--timestamp-bits", type=int, default=32)
    parser.add_argument("--first-sample-ticks", type=int, default=0)
    parser.add_argument("--initial-count", type=int, default=0)
    parser.add_argument("--skip", type=int, default=3, help="time stamping's sigma (default 3)")
    parser.add_argument("--plugin", help="estimator plugin file")
    parser.add_argument("--out", help="write the plot here (PNG, PDF, SVG) instead of showing it")
    args = parser.parse_args(argv)

    try:
        if (args.config is None) == (args.events is None):
            parser.error("give a config or --events")
        if args.config:
            replay = edgestamp.CompareConfig(args.config).replay(args.scenario)
        else:
            for key in ("clock_hz", "rate_hz", "counts_per_rev"):
                if getattr(args, key) is None:
                    parser.error(f"--events needs --{key.replace('_', '-')}")
            replay = edgestamp.Replay(args.events, clock_hz=args.clock_hz, rate_hz=args.rate_hz,
                                      counts_per_rev=args.counts_per_rev,
                                      counter_bits=args.counter_bits,
                                      timestamp_bits=args.timestamp_bits,
                                      first_sample_ticks=args.first_sample_ticks,
                                      initial_count=args.initial_count, truth=args.truth)
        plugin = edgestamp.Plugin(args.plugin)
        runs = [("naive", replay.run(replay.create(plugin, "naive_difference"))),
                ("time stamping σ = 0", replay.run(replay.create(plugin, "time_stamping"))),
                (f"time stamping σ = {args.skip}",
                 replay.run(replay.create(plugin, "time_stamping", skip=args.skip)))]
    except (edgestamp.PluginError, edgestamp.EstimatorError, edgestamp.ReplayError,
            edgestamp.ConfigError) as e:
        print(f"plot_naive_vs_ts: error: {e}", file=sys.stderr)
        return 2

    import matplotlib
    if args.out:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (velocity, acceleration) = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
    for label, est in runs:
        valid = est.valid()
        velocity.plot(replay.t[valid], est.velocity[valid], label=label, lw=0.8)
        acceleration.plot(replay.t[valid], est.acceleration[valid], label=label, lw=0.8)
    if replay.truth is not None:
        velocity.plot(replay.t, replay.truth["velocity"], "k--", lw=0.8, label="truth")
        acceleration.plot(replay.t, replay.truth["acceleration"], "k--", lw=0.8, label="truth")
    velocity.set_ylabel("velocity [rad/s]")
    acceleration.set_ylabel("acceleration [rad/s²]")
    acceleration.set_xlabel("t [s]")
    # Naive acceleration is orders of magnitude noisier: scale to time stamping's.
    ts = runs[-1][1]
    finite = ts.acceleration[ts.valid()]
    if len(finite):
        span = max(abs(finite.min()), abs(finite.max()), 1e-9)
        acceleration.set_ylim(-1.5 * span, 1.5 * span)
    velocity.legend(loc="upper right", fontsize="small")
    velocity.set_title(os.path.basename(args.config or args.events))
    figure.tight_layout()
    if args.out:
        figure.savefig(args.out, dpi=120)
        print(args.out)
    else:
        plt.show()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
