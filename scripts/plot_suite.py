#!/usr/bin/python3
"""Plots of a scenario suite run by `edgestamp compare` (an output directory with ranking.csv).

usage: plot_suite.py DIR [--out DIR/plots] [--calibration SCENARIO=FILE ...]

Writes:
  rms_by_scenario.png  RMS velocity (top) and acceleration (bottom) error of every ranked
      estimator in every scenario, grouped bars on a log scale, estimators in the order of
      overall_ranking.csv; a tuned estimator is shown at its chosen value
  auto_skip.png  the skip sigma in effect over time of every time_stamping estimator with
      skip: auto (the last column of its trace), one panel per scenario, with the tuned fixed
      sigma chosen for that scenario dashed and the reference's |velocity| in grey behind;
      skipped with a note when no estimator uses skip: auto
  edge_errors.png  the simulator's true per-edge position errors (<scenario>/edge_errors.csv),
      one line per distinct table, over a revolution and over the first four lines; with
      --calibration SCENARIO=FILE the table an estimator learned (calibration_file of a
      time_stamping estimator with calibrate: true, format in docs/time_stamping.md) is drawn
      over that scenario's true table, both with their mean removed (a common offset of all
      edges is not observable, so the learned table has zero mean)

plot_compare.py calls plot_all() when DIR has a ranking.csv. Reads only files; a missing or
malformed one ends the script with a one-line message and exit status 1. PNGs are
byte-for-byte reproducible. Needs Debian's python3-matplotlib and python3-numpy.
"""

import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only; never look for a display

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PROG = "plot_suite.py"

RANKING_COLUMNS = ["scenario", "rank", "estimator", "variant", "tuned", "rms_velocity",
                   "rms_acceleration", "velocity_ratio", "acceleration_ratio", "at_grid_end"]
OVERALL_COLUMNS = ["rank", "estimator", "scenarios", "geomean_velocity_ratio",
                   "geomean_acceleration_ratio", "mean_rank", "wins"]
PARAMETER_COLUMNS = ["scenario", "estimator", "key", "value"]
# Since issue 15 parameters.csv ends with the estimator's plugin (empty on scenario rows).
PARAMETER_COLUMNS_PLUGIN = PARAMETER_COLUMNS + ["plugin"]
EDGE_COLUMNS = ["edge", "true_offset_counts"]
COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
           "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]


class InputError(Exception):
    """A missing or malformed input file."""


def note(message):
    print(f"{PROG}: {message}", file=sys.stderr)


def read_csv(path):
    """The lines of a CSV file as lists of fields; InputError when it is missing or unreadable.
    plot_compare.py reads its CSVs with it too."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: missing")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            return list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(f"{path}: cannot read: {e}") from None


def read_table(path, columns):
    """Rows of a CSV with exactly `columns` as its header, as (line number, {column: text})."""
    lines = read_csv(path)
    if not lines or [h.strip() for h in lines[0]] != columns:
        found = ",".join(lines[0]) if lines else "nothing"
        raise InputError(f"{path}: header is '{found}', expected '{','.join(columns)}'")
    rows = []
    for n, row in enumerate(lines[1:], start=2):
        if not row:
            continue
        if len(row) != len(columns):
            raise InputError(f"{path}:{n}: {len(row)} fields, expected {len(columns)}")
        rows.append((n, dict(zip(columns, row))))
    return rows


def to_float(path, line, column, text):
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{path}:{line}: {column} '{text}' is not a number") from None


def ranked_variants(directory, scenario):
    """The variants ranking.csv ranks in `scenario`, best first; [] without a ranking.csv."""
    path = os.path.join(directory, "ranking.csv")
    if not os.path.isfile(path):
        return []
    return [r["variant"] for _, r in read_table(path, RANKING_COLUMNS) if r["scenario"] == scenario]


def read_ranking(directory):
    path = os.path.join(directory, "ranking.csv")
    scenarios, rows = [], {}
    for line, r in read_table(path, RANKING_COLUMNS):
        for column in ("rms_velocity", "rms_acceleration"):
            r[column] = to_float(path, line, column, r[column])
        if r["scenario"] not in rows:
            scenarios.append(r["scenario"])
        rows.setdefault(r["scenario"], {})[r["estimator"]] = r
    order = [r["estimator"] for _, r in
             read_table(os.path.join(directory, "overall_ranking.csv"), OVERALL_COLUMNS)]
    return scenarios, rows, order


def save(fig, path):
    # No Software/creation-time chunks: the same data gives the same bytes.
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    print(path)


def plot_rms_by_scenario(directory, out_dir):
    scenarios, rows, order = read_ranking(directory)
    if not scenarios:
        note("rms_by_scenario.png not written: ranking.csv has no rows")
        return
    fig, axes = plt.subplots(2, 1, figsize=(max(10, 1.1 * len(scenarios) + 3), 9), sharex=True,
                             layout="constrained")
    x = np.arange(len(scenarios))
    width = 0.85 / max(1, len(order))
    for ax, (column, label) in zip(axes, [("rms_velocity", "RMS velocity error [rad/s]"),
                                          ("rms_acceleration", "RMS acceleration error [rad/s²]")]):
        for i, estimator in enumerate(order):
            values = np.array([rows[s][estimator][column] if estimator in rows[s] else math.nan
                               for s in scenarios])
            values[~(values > 0)] = math.nan  # a log axis cannot show 0
            ax.bar(x + (i - (len(order) - 1) / 2) * width, values, width,
                   color=COLOURS[i % len(COLOURS)], label=estimator)
        ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(True, axis="y", which="both", alpha=0.3)
    axes[0].set_title("RMS error per scenario (tuned estimators at their best grid value)")
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
                   title="overall rank order", title_fontsize=9)
    axes[1].set_xticks(x)
    axes[1].set_xticklabels(scenarios, rotation=30, ha="right")
    save(fig, os.path.join(out_dir, "rms_by_scenario.png"))


def read_trace_columns(path, wanted):
    """Columns `wanted` of a trace CSV as float arrays (empty fields as NaN)."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: missing")
    with open(path, newline="", encoding="utf-8") as f:
        lines = list(csv.reader(f))
    header = lines[0] if lines else []
    missing = [c for c in wanted if c not in header]
    if missing:
        raise InputError(f"{path}: no column '{missing[0]}' (header '{','.join(header)}')")
    index = [header.index(c) for c in wanted]
    data = np.full((len(lines) - 1, len(wanted)), math.nan)
    for i, row in enumerate(lines[1:]):
        for j, k in enumerate(index):
            if row[k] != "":
                data[i, j] = to_float(path, i + 2, wanted[j], row[k])
    return [data[:, j] for j in range(len(wanted))]


def plot_auto_skip(directory, out_dir):
    path = os.path.join(directory, "parameters.csv")
    parameters = {}
    columns = PARAMETER_COLUMNS_PLUGIN if read_csv(path)[:1] == [PARAMETER_COLUMNS_PLUGIN] \
        else PARAMETER_COLUMNS
    for _, r in read_table(path, columns):
        parameters.setdefault((r["scenario"], r["estimator"]), {})[r["key"]] = r["value"]
    scenarios, rows, _ = read_ranking(directory)
    panels = []
    for s in scenarios:
        autos, fixed = [], []
        for estimator, r in rows[s].items():
            p = parameters.get((s, r["variant"]), {})
            if p.get("strategy") != "time_stamping":
                continue
            if p.get("skip") == "auto":
                autos.append(r["variant"])
            elif r["tuned"].startswith("skip=") or ",skip=" in r["tuned"]:
                fixed.append((estimator, float(p["skip"])))
        if autos:
            panels.append((s, autos, fixed))
    if not panels:
        note("auto_skip.png not written: no time_stamping estimator with skip: auto")
        return
    columns = 2 if len(panels) > 1 else 1
    nrows = math.ceil(len(panels) / columns)
    fig, axes = plt.subplots(nrows, columns, figsize=(13, 2.4 * nrows + 1), sharex=True,
                             squeeze=False, layout="constrained")
    for ax, (scenario, autos, fixed) in zip(axes.flat, panels):
        t, v = read_trace_columns(os.path.join(directory, scenario, "reference.csv"),
                                  ["t", "velocity"])
        behind = ax.twinx()
        behind.fill_between(t, np.abs(v), color="0.85", lw=0)
        behind.set_ylabel("|v| [rad/s]", color="0.5", fontsize=8)
        behind.tick_params(labelsize=7, colors="0.5")
        ax.set_zorder(behind.get_zorder() + 1)
        ax.patch.set_visible(False)
        for i, variant in enumerate(autos):
            ts, skip = read_trace_columns(os.path.join(directory, scenario, variant + ".csv"),
                                          ["t", "skip"])
            ax.step(ts, skip, where="post", color=COLOURS[i % len(COLOURS)], lw=1.1,
                    label=f"{variant} (auto)")
        for i, (name, sigma) in enumerate(fixed):
            ax.axhline(sigma, color=COLOURS[(i + len(autos)) % len(COLOURS)], ls="--", lw=1.0,
                       label=f"{name}: tuned σ = {sigma:g}")
        ax.set_title(scenario, fontsize=9)
        ax.set_ylabel("skip σ", fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")
    fig.suptitle("Skip σ chosen over time by skip: auto, against the tuned fixed σ")
    save(fig, os.path.join(out_dir, "auto_skip.png"))


def read_learned(path):
    """offset_counts per edge of an edge calibration file (docs/time_stamping.md)."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: missing")
    offsets = []
    with open(path, encoding="utf-8") as f:
        for n, text in enumerate(f, start=1):
            fields = text.split()
            if (not fields or fields[0].startswith("#")
                    or fields[0] in ("edgestamp-edge-calibration", "counts_per_rev")):
                continue  # the host's envelope (# lines), the header, counts_per_rev N
            if len(fields) != 4:
                raise InputError(
                    f"{path}:{n}: expected 'edge offset_counts first_stage_counts updates'")
            offsets.append(to_float(path, n, "offset_counts", fields[1]))
    return np.array(offsets)


def plot_edge_errors(directory, out_dir, calibrations):
    scenarios, _, _ = read_ranking(directory)
    tables = []  # (offsets, [scenarios]) per distinct table
    for s in scenarios:
        path = os.path.join(directory, s, "edge_errors.csv")
        if not os.path.isfile(path):
            continue
        offsets = np.array([to_float(path, n, "true_offset_counts", r["true_offset_counts"])
                            for n, r in read_table(path, EDGE_COLUMNS)])
        for known, names in tables:
            if known.shape == offsets.shape and np.array_equal(known, offsets):
                names.append(s)
                break
        else:
            tables.append((offsets, [s]))
    if not tables:
        note("edge_errors.png not written: no <scenario>/edge_errors.csv (replayed data?)")
        return
    fig, (whole, zoom) = plt.subplots(2, 1, figsize=(12, 7.5), layout="constrained")
    for i, (offsets, names) in enumerate(tables):
        label = names[0] + (f" and {len(names) - 1} more" if len(names) > 1 else "")
        colour = COLOURS[i % len(COLOURS)]
        edges = np.arange(len(offsets))
        learned = [(scenario, read_learned(file), file) for scenario, file in calibrations
                   if scenario in names]
        if learned:
            # The learned table has zero mean: compare the true one on the same footing.
            offsets = offsets - np.mean(offsets)
            label += " (mean removed)"
        whole.plot(edges, offsets, color=colour, lw=0.8, label=f"true: {label}")
        zoom.plot(edges[:16], offsets[:16], color=colour, marker="o", lw=1.0,
                  label=f"true: {label}")
        for scenario, table, file in learned:
            if len(table) != len(offsets):
                raise InputError(f"{file}: {len(table)} edges, {scenario} has {len(offsets)}")
            whole.plot(edges, table, color="black", lw=0.8, ls="--", label=f"learned: {scenario}")
            zoom.plot(edges[:16], table[:16], color="black", marker="x", ls="--",
                      label=f"learned: {scenario}")
    whole.set_title("True position error of each edge (simulator), over a revolution")
    zoom.set_title("The first four lines: A↑ B↑ A↓ B↓ per line")
    for ax in (whole, zoom):
        ax.set_xlabel("edge e (count at which the counter reads e moving up)")
        ax.set_ylabel("position − e [counts]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, os.path.join(out_dir, "edge_errors.png"))


def plot_all(directory, out_dir, calibrations=()):
    plot_rms_by_scenario(directory, out_dir)
    plot_auto_skip(directory, out_dir)
    plot_edge_errors(directory, out_dir, calibrations)


def main(argv):
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    parser.add_argument("dir", metavar="DIR", help="output directory of `edgestamp compare`")
    parser.add_argument("--out", metavar="DIR", help="where the PNGs go (default: DIR/plots)")
    parser.add_argument("--calibration", action="append", default=[], metavar="SCENARIO=FILE",
                        help="a learned edge table to draw over SCENARIO's true one")
    args = parser.parse_args(argv)
    try:
        calibrations = []
        for item in args.calibration:
            if "=" not in item:
                raise InputError(f"--calibration '{item}': expected SCENARIO=FILE")
            calibrations.append(tuple(item.split("=", 1)))
        out_dir = args.out if args.out is not None else os.path.join(args.dir, "plots")
        os.makedirs(out_dir, exist_ok=True)
        plot_all(args.dir, out_dir, calibrations)
    except InputError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"{PROG}: error: {e.filename or ''}: {e.strerror}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
