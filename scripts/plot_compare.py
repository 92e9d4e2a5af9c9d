#!/usr/bin/python3
"""Plots of an `edgestamp compare` output directory, modelled on Merry et al. (time stamping
with skip), Figs. 6-10.

usage: plot_compare.py DIR [--scenario NAME] [--estimators a,b,c] [--window T0 T1]
                           [--out DIR/plots]

Writes, for one scenario (default: the one whose amplitude_rad is closest to pi/2, else the
first):
  position.png, velocity.png, acceleration.png  reference (dashed black) and each estimator over
      a time window (default 1.0-3.0 s, cut to the data), with each estimator's error
      x_ref - x_hat below it and its RMS error from summary.csv in the legend; a line more than
      5x larger than the rest (the naive acceleration) is named in the legend, not drawn
  acceleration_psd.png  Welch PSD of the reference's and each estimator's acceleration, log-log
and, over all scenarios:
  rms_vs_skip.png  RMS velocity and acceleration error against skip sigma, one line per scenario
      (skipped with a note on stderr when no time_stamping estimators differ by skip)
  and, when DIR has a ranking.csv, the suite plots of plot_suite.py (next to this script):
  rms_by_scenario.png, auto_skip.png, edge_errors.png

Estimators (default): for a tuned run (DIR has tuning.csv) the ranked ones of ranking.csv (each
tuned estimator at its chosen value); else the naive_difference ones and the time_stamping ones with skip 0 and skip 3,
as parameters.csv describes them; all of them when none of those exist. Only estimators with a
trace file count (`traces: ranked` writes none for the grid points not chosen). Names in
--estimators may contain commas inside brackets (ts[events=5,skip=3]).

Reads only files; any missing or malformed one ends the script with a one-line message and
exit status 1. Without DIR/<scenario>/reference.csv the time plots show the estimators alone,
provided summary.csv has no errors for them either (a run without a reference). Output is
byte-for-byte reproducible (no timestamps or versions in the PNGs). Needs Debian's
python3-matplotlib and python3-numpy.
"""

import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only; never look for a display

import matplotlib.mlab as mlab  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import plot_suite  # noqa: E402  (next to this script: Python puts its directory on sys.path)

PROG = "plot_compare.py"

SUMMARY_COLUMNS = ["scenario", "estimator", "samples", "rms_position", "rms_velocity",
                   "rms_acceleration", "max_position", "max_velocity", "max_acceleration"]
PARAMETER_COLUMNS = ["scenario", "estimator", "key", "value"]
# Since issue 15 parameters.csv ends with the estimator's plugin (empty on scenario rows).
PARAMETER_COLUMNS_PLUGIN = PARAMETER_COLUMNS + ["plugin"]
TRACE_COLUMNS = ["sample", "t", "position", "velocity", "acceleration", "status"]
# Since issue 7 a trace ends with the skip in effect (empty for the reference); older output
# directories have the six columns above.
TRACE_COLUMNS_SKIP = TRACE_COLUMNS + ["skip"]

STATUS_VALID = 1  # EDGESTAMP_STATUS_VALID in plugin_abi.h

# (column, symbol, unit) of the three signals, in trace-column terms.
QUANTITIES = [("position", "x", "rad"), ("velocity", "v", "rad/s"),
              ("acceleration", "a", "rad/s²")]

DEFAULT_WINDOW_S = (1.0, 3.0)
# An axis is scaled to the largest series, except that a series more than this many times larger
# than the next one (the naive acceleration, typically 100x the rest) is left off scale and named
# in the panel: otherwise it flattens every other line.
OFF_SCALE_FACTOR = 5.0

# The naive estimator is the paper's "quantized measurement", drawn light grey as there; the
# others get distinct colours, in selection order.
NAIVE_COLOUR = "0.6"
NAIVE_ALPHA = 0.7
REFERENCE_STYLE = ("black", 1.4, 100, "--")
COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
           "tab:pink", "tab:olive", "tab:cyan"]


class InputError(Exception):
    """A missing or malformed input file, or an argument that does not match the data."""


def fail(message):
    print(f"{PROG}: error: {message}", file=sys.stderr)
    sys.exit(1)


def note(message):
    print(f"{PROG}: {message}", file=sys.stderr)


# ---------------------------------------------------------------------------------------------
# Reading


def split_names(text):
    """Splits a comma-separated list, keeping commas inside [...] (sweep variants' names)."""
    names, depth, current = [], 0, ""
    for c in text:
        if c == "," and depth == 0:
            names.append(current)
            current = ""
            continue
        depth += (c == "[") - (c == "]")
        current += c
    names.append(current)
    return [n.strip() for n in names if n.strip()]


def read_rows(path, columns, alternative=None):
    """Rows of a CSV with exactly `columns` (or `alternative`) as its header, as (line number,
    fields). Missing or unreadable: plot_suite.InputError, which main() reports alike."""
    lines = plot_suite.read_csv(path)
    if not lines:
        raise InputError(f"{path}: empty file")
    header = [h.strip() for h in lines[0]]
    if header != columns and header != alternative:
        raise InputError(f"{path}: header is '{','.join(header)}', expected '{','.join(columns)}'")
    return [(n, row) for n, row in enumerate(lines[1:], start=2) if row]


def number(path, line, column, text, allow_empty=False):
    if allow_empty and text.strip() == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{path}:{line}: {column} '{text}' is not a number") from None


class Results:
    """summary.csv and parameters.csv of one output directory."""

    def __init__(self, directory):
        self.directory = directory
        self.scenarios = []  # in file order
        self.estimators = {}  # scenario -> [estimator] in file order
        self.summary = {}  # (scenario, estimator) -> {column: float}
        self.scenario_parameters = {}  # scenario -> {key: value}
        self.estimator_parameters = {}  # (scenario, estimator) -> {key: value}
        self._read_summary()
        self._read_parameters()

    def _split_names(self, path, line, fields):
        """(scenario, estimator) from the leading fields of a row.

        compare writes names unquoted, and sweep variants' names hold commas
        (ts[events=5,skip=3], A,amplitude_rad=1), so a row may have more fields than the header;
        the split that names an existing DIR/<scenario>/<estimator>.csv is the right one.
        """
        if len(fields) == 2:
            return fields[0], fields[1]
        if fields[-1] == "":  # a scenario row of parameters.csv: the estimator is empty
            return ",".join(fields[:-1]), ""
        matches = []
        for k in range(1, len(fields)):
            scenario, estimator = ",".join(fields[:k]), ",".join(fields[k:])
            if os.path.isfile(os.path.join(self.directory, scenario, estimator + ".csv")):
                matches.append((scenario, estimator))
        if len(matches) != 1:
            raise InputError(f"{path}:{line}: cannot tell the scenario from the estimator in "
                             f"'{','.join(fields)}' (names with commas should be quoted)")
        return matches[0]

    def _read_summary(self):
        path = os.path.join(self.directory, "summary.csv")
        rows = read_rows(path, SUMMARY_COLUMNS)
        if not rows:
            raise InputError(f"{path}: no rows")
        numeric = SUMMARY_COLUMNS[2:]
        for line, row in rows:
            if len(row) < len(SUMMARY_COLUMNS):
                raise InputError(f"{path}:{line}: {len(row)} fields, expected "
                                 f"{len(SUMMARY_COLUMNS)}")
            scenario, estimator = self._split_names(path, line, row[:len(row) - len(numeric)])
            values = row[len(row) - len(numeric):]
            # Metrics are empty when the run had no reference.
            self.summary[(scenario, estimator)] = {
                c: number(path, line, c, v, allow_empty=(c != "samples"))
                for c, v in zip(numeric, values)}
            if scenario not in self.estimators:
                self.scenarios.append(scenario)
                self.estimators[scenario] = []
            if estimator in self.estimators[scenario]:
                raise InputError(f"{path}:{line}: {scenario}/{estimator} listed twice")
            self.estimators[scenario].append(estimator)

    def _read_parameters(self):
        path = os.path.join(self.directory, "parameters.csv")
        with_plugin = plot_suite.read_csv(path)[:1] == [PARAMETER_COLUMNS_PLUGIN]
        for line, row in read_rows(path, PARAMETER_COLUMNS, PARAMETER_COLUMNS_PLUGIN):
            if with_plugin:
                row = row[:-1]  # the plugin's path: quoted when it holds a comma
            if len(row) < len(PARAMETER_COLUMNS):
                raise InputError(f"{path}:{line}: {len(row)} fields, expected "
                                 f"{len(PARAMETER_COLUMNS)}")
            # key is an identifier; value may be anything, so only the names take extra commas.
            scenario, estimator = self._split_names(path, line, row[:-2])
            key, value = row[-2], row[-1]
            if scenario not in self.estimators:
                raise InputError(f"{path}:{line}: scenario '{scenario}' is not in summary.csv")
            if estimator == "":
                self.scenario_parameters.setdefault(scenario, {})[key] = value
            else:
                self.estimator_parameters.setdefault((scenario, estimator), {})[key] = value

    def parameter(self, scenario, estimator, key):
        if estimator:
            return self.estimator_parameters.get((scenario, estimator), {}).get(key)
        return self.scenario_parameters.get(scenario, {}).get(key)

    def amplitude_rad(self, scenario):
        value = self.parameter(scenario, "", "amplitude_rad")
        try:
            return float(value) if value is not None else None
        except ValueError:
            return None

    def skip(self, scenario, estimator):
        """The skip of a time_stamping estimator, or None."""
        if self.parameter(scenario, estimator, "strategy") != "time_stamping":
            return None
        value = self.parameter(scenario, estimator, "skip")
        try:
            skip = float(value) if value is not None else None
        except ValueError:
            return None
        return int(skip) if skip is not None and skip.is_integer() else skip


class Trace:
    """One <estimator>.csv or reference.csv."""

    def __init__(self, path):
        rows = read_rows(path, TRACE_COLUMNS, TRACE_COLUMNS_SKIP)
        if len(rows) < 2:
            raise InputError(f"{path}: fewer than 2 samples")
        columns = TRACE_COLUMNS if len(rows[0][1]) == len(TRACE_COLUMNS) else TRACE_COLUMNS_SKIP
        data = np.empty((len(rows), len(columns)))
        for i, (line, row) in enumerate(rows):
            if len(row) != len(columns):
                raise InputError(f"{path}:{line}: {len(row)} fields, expected {len(columns)}")
            for j, (column, text) in enumerate(zip(columns, row)):
                data[i, j] = number(path, line, column, text, allow_empty=(column == "skip"))
        for j in (0, 5):
            bad = np.flatnonzero((data[:, j] != np.round(data[:, j])) | (data[:, j] < 0))
            if len(bad):
                line = rows[bad[0]][0]
                raise InputError(f"{path}:{line}: {TRACE_COLUMNS[j]} is not a non-negative "
                                 "integer")
        self.path = path
        self.sample = data[:, 0].astype(np.int64)
        self.t = data[:, 1]
        self.position = data[:, 2]
        self.velocity = data[:, 3]
        self.acceleration = data[:, 4]
        self.status = data[:, 5].astype(np.int64)
        # NaN where the file has no skip (the reference, or a directory from before issue 7).
        self.skip = data[:, 6] if len(columns) > 6 else np.full(len(rows), math.nan)
        if np.any(np.diff(self.sample) <= 0):
            raise InputError(f"{path}: sample numbers are not increasing")

    def column(self, name):
        return getattr(self, name)


# ---------------------------------------------------------------------------------------------
# Choosing what to plot


def default_scenario(results):
    with_amplitude = [(abs(results.amplitude_rad(s) - math.pi / 2), i, s)
                      for i, s in enumerate(results.scenarios)
                      if results.amplitude_rad(s) is not None]
    return min(with_amplitude)[2] if with_amplitude else results.scenarios[0]


def default_estimators(results, scenario):
    traced = [e for e in results.estimators[scenario]
              if os.path.isfile(os.path.join(results.directory, scenario, e + ".csv"))]
    # A tuned run ranks one variant per estimator; without tuning the paper's choice stands.
    tuned = os.path.isfile(os.path.join(results.directory, "tuning.csv"))
    ranked = plot_suite.ranked_variants(results.directory, scenario) if tuned else []
    if ranked:
        return [e for e in ranked if e in traced] or traced
    chosen = []
    for estimator in traced:
        strategy = results.parameter(scenario, estimator, "strategy")
        if strategy == "naive_difference" or results.skip(scenario, estimator) in (0, 3):
            chosen.append(estimator)
    return chosen or traced


def pi_fraction(value):
    """'π/2'-style text for a multiple of pi with a small denominator, else None."""
    for denominator in (1, 2, 3, 4, 6, 8, 12, 16, 32, 64):
        n = value * denominator / math.pi
        if abs(n - round(n)) < 1e-6 * max(1.0, abs(n)) and round(n) != 0:
            n = int(round(n))
            numerator = {1: "", -1: "-"}.get(n, str(n))
            return f"{numerator}π" + (f"/{denominator}" if denominator > 1 else "")
    return None


def amplitude_text(amplitude_rad):
    fraction = pi_fraction(amplitude_rad)
    if fraction:
        return f"A = {fraction} rad"
    return f"A = {amplitude_rad:.4g} rad"


def scenario_title(results, scenario):
    amplitude = results.amplitude_rad(scenario)
    return f"{scenario} ({amplitude_text(amplitude)})" if amplitude is not None else scenario


# ---------------------------------------------------------------------------------------------
# Plotting


def style(results, scenario, estimators):
    """(colour, line width, z-order, line style) per estimator."""
    styles, next_colour = {}, 0
    for e in estimators:
        if results.parameter(scenario, e, "strategy") == "naive_difference":
            styles[e] = (NAIVE_COLOUR, 0.8, 2, "-")
        else:
            styles[e] = (COLOURS[next_colour % len(COLOURS)], 1.1, 3 + next_colour, "-")
            next_colour += 1
    return styles


def scaled_limits(series, centre=0.0):
    """Symmetric y-limits around `centre` that hold every series but off-scale outliers.

    Series are set aside largest first while one is more than OFF_SCALE_FACTOR times the next,
    and never more than a minority of them, so a panel always shows most of its lines.
    Returns ((low, high), set of indices of the series left off scale, extents)."""
    def extent(s):
        finite = s[np.isfinite(s)]
        return float(np.max(np.abs(finite - centre))) if len(finite) else 0.0

    extents = [extent(s) for s in series]
    order = sorted(range(len(series)), key=lambda i: -extents[i])
    off_scale = []
    while len(off_scale) < (len(series) - 1) // 2:
        largest, next_largest = order[len(off_scale)], order[len(off_scale) + 1]
        ratio_limit = OFF_SCALE_FACTOR * extents[next_largest]
        if not (extents[next_largest] > 0 and extents[largest] > ratio_limit):
            break
        off_scale.append(largest)
    kept = [extents[i] for i in range(len(series)) if i not in off_scale]
    half = 1.08 * max(kept) if kept and max(kept) > 0 else 1.0
    return (centre - half, centre + half), set(off_scale), extents


def aligned(reference, trace):
    """Indices into reference and trace of the samples both have."""
    _, ir, it = np.intersect1d(reference.sample, trace.sample, assume_unique=True,
                               return_indices=True)
    return ir, it


def save(fig, path):
    # No Software/creation-time chunks: the same data gives the same bytes.
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    print(path)


def plot_signal(results, scenario, reference, traces, styles, quantity, window, out_dir):
    column, symbol, unit = QUANTITIES[quantity]
    metric = "rms_" + column
    t0, t1 = window

    def in_window(t):
        return (t >= t0) & (t <= t1)

    # (label, t, y, style) per line of each panel; reference last so that it is drawn on top.
    signals, errors = [], []
    for name, trace in traces.items():
        mask = in_window(trace.t)
        signals.append((name, trace.t[mask], trace.column(column)[mask], styles[name]))
        if reference is not None:
            ir, it = aligned(reference, trace)
            t = reference.t[ir]
            m = in_window(t)
            e = reference.column(column)[ir][m] - trace.column(column)[it][m]
            rms = results.summary[(scenario, name)][metric]
            label = f"{name}: {rms:.3g}" if math.isfinite(rms) else name
            errors.append((label, t[m], e, styles[name]))
    centre = 0.0
    if reference is not None:
        mask = in_window(reference.t)
        ref = reference.column(column)[mask]
        if len(ref):
            centre = 0.5 * (float(np.max(ref)) + float(np.min(ref)))
        signals.append(("reference", reference.t[mask], ref, REFERENCE_STYLE))

    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(11, 7),
                                      gridspec_kw={"height_ratios": [2, 1]},
                                      layout="constrained")

    def draw(ax, lines, centre_value, legend_title):
        limits, off, extents = scaled_limits([y for _, _, y, _ in lines], centre_value)
        for i, (label, t, y, (colour, width, z, dashes)) in enumerate(lines):
            if i in off:
                # Drawn clipped it would only paint the panel grey; its size is in the legend.
                label += f" (off scale: {extents[i]:.3g})"
                ax.plot([], [], color=colour, lw=width, ls=dashes, label=label)
            else:
                ax.plot(t, y, color=colour, lw=width, ls=dashes, zorder=z, label=label,
                        alpha=NAIVE_ALPHA if colour == NAIVE_COLOUR else 1.0)
        ax.set_ylim(*limits)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9, title=legend_title,
                  title_fontsize=9)

    draw(top, signals, centre, f"signal [{unit}]")
    top.set_ylabel(f"{column} ${symbol}$ [{unit}]")
    top.set_title(f"{column.capitalize()}: {scenario_title(results, scenario)}")
    if errors:
        draw(bottom, errors, 0.0, f"RMS error [{unit}]")
        bottom.axhline(0.0, color="black", lw=0.6, zorder=1)
    else:
        bottom.text(0.5, 0.5, "no reference: errors not available", ha="center", va="center",
                    transform=bottom.transAxes, color="0.4")
        bottom.set_yticks([])
    bottom.set_ylabel(f"error ${symbol}_\\mathrm{{ref}} - \\hat{{{symbol}}}$ [{unit}]")
    bottom.set_xlabel("time $t$ [s]")
    bottom.set_xlim(t0, t1)
    save(fig, os.path.join(out_dir, f"{column}.png"))


def welch_psd(x, rate_hz):
    nfft = 1024
    while nfft > len(x) and nfft > 16:
        nfft //= 2
    pxx, freqs = mlab.psd(x, NFFT=nfft, Fs=rate_hz, detrend="mean", window=mlab.window_hanning,
                          noverlap=nfft // 2)
    return freqs[1:], pxx[1:]  # no DC on a log axis


def sample_rate_hz(trace):
    # t is written with 9 significant digits, so long runs are only uniform to a fraction of a
    # step; a gap or a repeated sample is what must not pass.
    step = (float(trace.t[-1]) - float(trace.t[0])) / (len(trace.t) - 1)
    if not step > 0 or np.max(np.abs(np.diff(trace.t) - step)) > 0.25 * step:
        raise InputError(f"{trace.path}: t is not uniformly sampled, cannot take a PSD")
    return 1.0 / step


def plot_psd(results, scenario, reference, traces, styles, out_dir):
    # Warm-up output is not what the estimator produces in operation: start where every
    # selected estimator has reported a valid sample.
    first_sample = max((int(tr.sample[np.argmax((tr.status & STATUS_VALID) != 0)])
                        for tr in traces.values() if np.any(tr.status & STATUS_VALID)),
                       default=None)
    fig, ax = plt.subplots(figsize=(11, 6), layout="constrained")
    series = [(name, tr, styles[name]) for name, tr in traces.items()]
    if reference is not None:
        series.append(("reference", reference, REFERENCE_STYLE))
    nfft_used = None
    lowest_estimator_psd = None
    for name, trace, (colour, width, z, dashes) in series:
        mask = trace.sample >= first_sample if first_sample is not None else slice(None)
        x = trace.acceleration[mask]
        if len(x) < 32:
            raise InputError(f"{trace.path}: too few valid samples for a PSD")
        freqs, pxx = welch_psd(x, sample_rate_hz(trace))
        nfft_used = 2 * len(freqs)
        positive = pxx[pxx > 0]
        if name != "reference" and len(positive):
            lowest = float(np.min(positive))
            lowest_estimator_psd = min(lowest, lowest_estimator_psd or lowest)
        ax.loglog(freqs, pxx, color=colour, lw=width, zorder=z, ls=dashes, label=name)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("PSD of acceleration [(rad/s²)²/Hz]")
    ax.set_title(f"Acceleration PSD: {scenario_title(results, scenario)}  "
                 f"(Welch, Hann, {nfft_used}-sample segments, 50 % overlap)")
    # An exact or filtered reference falls to rounding level at high frequencies; scaling to
    # it would squash the estimators' noise floors into the top of the plot.
    if lowest_estimator_psd is not None:
        ax.set_ylim(bottom=10.0 ** (math.floor(math.log10(lowest_estimator_psd)) - 2))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    save(fig, os.path.join(out_dir, "acceleration_psd.png"))


def plot_rms_vs_skip(results, out_dir):
    # One line per scenario and time_stamping family (its parameters other than skip).
    lines = {}
    for scenario in results.scenarios:
        for estimator in results.estimators[scenario]:
            skip = results.skip(scenario, estimator)
            if skip is None:
                continue
            family = tuple(sorted((k, v) for k, v in
                                  results.estimator_parameters[(scenario, estimator)].items()
                                  if k != "skip"))
            lines.setdefault((scenario, family), []).append(
                (skip, results.summary[(scenario, estimator)]))
    lines = {k: sorted(v, key=lambda p: p[0]) for k, v in lines.items()
             if len({skip for skip, _ in v}) >= 2}
    if not lines:
        note("rms_vs_skip.png not written: no time_stamping estimators that differ by skip "
             "in parameters.csv")
        return
    families = sorted({family for _, family in lines}, key=str)
    has_values = False
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.5), layout="constrained")
    scenario_colour = {s: COLOURS[i % len(COLOURS)] for i, s in enumerate(results.scenarios)}
    # Marker per scenario, line style per family: lines that coincide stay distinguishable.
    markers = ["o", "s", "^", "D", "v", "P", "X", "*"]
    dash_styles = ["-", "--", ":", "-."]
    for (scenario, family), points in lines.items():
        label = (amplitude_text(results.amplitude_rad(scenario))
                 if results.amplitude_rad(scenario) is not None else scenario)
        if len(families) > 1:
            label += " " + ",".join(f"{k}={v}" for k, v in family if k != "strategy")
        skips = [p[0] for p in points]
        for ax, metric in zip(axes, ["rms_velocity", "rms_acceleration"]):
            values = np.array([p[1][metric] for p in points])
            ok = np.isfinite(values) & (values > 0)
            if not np.any(ok):
                continue
            has_values = True
            index = results.scenarios.index(scenario)
            ax.semilogy(np.array(skips)[ok], values[ok], color=scenario_colour[scenario],
                        marker=markers[index % len(markers)], ms=7 - 1.2 * (index % 4),
                        ls=dash_styles[families.index(family) % len(dash_styles)], lw=1.3,
                        label=label)
    if not has_values:
        plt.close(fig)
        note("rms_vs_skip.png not written: summary.csv has no RMS errors (no reference)")
        return
    fig.suptitle("Time stamping: RMS error against skip σ, per scenario")
    all_skips = sorted({p[0] for points in lines.values() for p in points})
    for ax, (quantity, unit) in zip(axes, [("velocity", "rad/s"), ("acceleration", "rad/s²")]):
        ax.set_xlabel("skip σ [counts]")
        ax.set_ylabel(f"RMS {quantity} error [{unit}]")
        ax.set_title(f"RMS {quantity} error against skip")
        ax.set_xticks(all_skips)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=9, title="scenario")
    save(fig, os.path.join(out_dir, "rms_vs_skip.png"))


# ---------------------------------------------------------------------------------------------


def main(argv):
    parser = argparse.ArgumentParser(
        prog=PROG, description="Plots of an edgestamp compare output directory (paper Figs. 6-10).")
    parser.add_argument("dir", metavar="DIR", help="output directory of `edgestamp compare`")
    parser.add_argument("--scenario", metavar="NAME",
                        help="scenario of the time and PSD plots (default: amplitude_rad "
                             "closest to pi/2, else the first)")
    parser.add_argument("--estimators", metavar="a,b,c",
                        help="estimators to plot (default: naive_difference, time_stamping "
                             "skip 0 and skip 3; else all)")
    parser.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"),
                        help="time window of the time plots [s] (default: 1.0 3.0)")
    parser.add_argument("--out", metavar="DIR", help="where the PNGs go (default: DIR/plots)")
    args = parser.parse_args(argv)

    try:
        if not os.path.isdir(args.dir):
            raise InputError(f"{args.dir}: not a directory")
        results = Results(args.dir)

        scenario = args.scenario if args.scenario is not None else default_scenario(results)
        if scenario not in results.estimators:
            raise InputError(f"no scenario '{scenario}' in summary.csv (have: "
                             f"{', '.join(results.scenarios)})")
        if args.estimators is not None:
            estimators = split_names(args.estimators)
            unknown = [e for e in estimators if e not in results.estimators[scenario]]
            if unknown or not estimators:
                raise InputError(f"no estimator '{', '.join(unknown) or args.estimators}' in "
                                 f"scenario {scenario} (have: "
                                 f"{', '.join(results.estimators[scenario])})")
        else:
            estimators = default_estimators(results, scenario)

        scenario_dir = os.path.join(args.dir, scenario)
        traces = {e: Trace(os.path.join(scenario_dir, e + ".csv")) for e in estimators}
        reference_path = os.path.join(scenario_dir, "reference.csv")
        reference = None
        if os.path.exists(reference_path):
            reference = Trace(reference_path)
        elif all(math.isnan(results.summary[(scenario, e)]["rms_velocity"]) for e in estimators):
            note(f"{reference_path} absent and summary.csv has no errors: plotting without a "
                 "reference")
        else:
            raise InputError(f"{reference_path}: missing")

        t_first = min(float(tr.t[0]) for tr in traces.values())
        t_last = max(float(tr.t[-1]) for tr in traces.values())
        if args.window is not None:
            window = tuple(args.window)
            if not window[0] < window[1]:
                raise InputError(f"--window {window[0]:g} {window[1]:g}: T0 must be below T1")
            if window[1] < t_first or window[0] > t_last:
                raise InputError(f"--window {window[0]:g} {window[1]:g} s is outside the data "
                                 f"({t_first:g} to {t_last:g} s)")
        elif max(t_first, DEFAULT_WINDOW_S[0]) < min(t_last, DEFAULT_WINDOW_S[1]):
            # Past the warm-up, two periods of the paper's 1 Hz sine: detail stays visible.
            window = (max(t_first, DEFAULT_WINDOW_S[0]), min(t_last, DEFAULT_WINDOW_S[1]))
        else:
            window = (t_first, t_last)

        out_dir = args.out if args.out is not None else os.path.join(args.dir, "plots")
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as e:
            raise InputError(f"{out_dir}: cannot create: {e.strerror}") from None

        styles = style(results, scenario, estimators)
        for quantity in range(len(QUANTITIES)):
            plot_signal(results, scenario, reference, traces, styles, quantity, window, out_dir)
        plot_psd(results, scenario, reference, traces, styles, out_dir)
        plot_rms_vs_skip(results, out_dir)
        if os.path.isfile(os.path.join(args.dir, "ranking.csv")):
            plot_suite.plot_all(args.dir, out_dir)
    except (InputError, plot_suite.InputError) as e:
        fail(str(e))
    except OSError as e:
        fail(f"{e.filename or ''}: {e.strerror}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
