"""Readers for what `edgestamp compare` writes into its output folder (docs/compare.md,
"Output files"), as NumPy arrays without pandas.

Tables come back as dicts of column name -> array (text columns as arrays of str, numbers as
float64 with NaN where compare left the field empty, counts and flags as int64), traces as
structured arrays. Fields are RFC 4180 (compare quotes names that hold commas, such as sweep
variants "ts[events=8,skip=3]"). A file that is not what compare writes raises ResultsError
naming the file and line.
"""

import csv
import math
import os

import numpy as np

SUMMARY = "summary.csv"
PARAMETERS = "parameters.csv"
RANKING = "ranking.csv"
OVERALL_RANKING = "overall_ranking.csv"
TUNING = "tuning.csv"
REFERENCE = "reference.csv"

# column -> kind: "s" text, "f" float (empty: NaN), "i" integer
SUMMARY_COLUMNS = {"scenario": "s", "estimator": "s", "samples": "i", "rms_position": "f",
                   "rms_velocity": "f", "rms_acceleration": "f", "max_position": "f",
                   "max_velocity": "f", "max_acceleration": "f"}
PARAMETER_COLUMNS = {"scenario": "s", "estimator": "s", "key": "s", "value": "s", "plugin": "s"}
RANKING_COLUMNS = {"scenario": "s", "rank": "i", "estimator": "s", "variant": "s", "tuned": "s",
                   "rms_velocity": "f", "rms_acceleration": "f", "velocity_ratio": "f",
                   "acceleration_ratio": "f", "at_grid_end": "i"}
OVERALL_RANKING_COLUMNS = {"rank": "i", "estimator": "s", "scenarios": "i",
                           "geomean_velocity_ratio": "f", "geomean_acceleration_ratio": "f",
                           "mean_rank": "f", "wins": "i"}
TUNING_COLUMNS = {"scenario": "s", "estimator": "s", "variant": "s", "key": "s", "value": "s",
                  "rms_velocity": "f", "rms_acceleration": "f", "chosen": "i"}
TRACE_COLUMNS = ("sample", "t", "position", "velocity", "acceleration", "status", "skip")
# skip is -1 where the file has none (reference.csv, or a trace from before issue 7).
TRACE_DTYPE = np.dtype([("sample", np.int64), ("t", np.float64), ("position", np.float64),
                        ("velocity", np.float64), ("acceleration", np.float64),
                        ("status", np.int64), ("skip", np.int64)])


class ResultsError(ValueError):
    """A compare output file that is missing or not in compare's format: "PATH[:LINE]: what"."""


def _rows(path):
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise ResultsError(f"{path}: missing")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            return list(csv.reader(f, strict=True))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise ResultsError(f"{path}: cannot read: {e}") from None


def _value(path, line, column, kind, text):
    if kind == "s":
        return text
    if kind == "f":
        if text == "":
            return math.nan
        try:
            return float(text)
        except ValueError:
            raise ResultsError(f"{path}:{line}: {column} '{text}' is not a number") from None
    try:
        return int(text)
    except ValueError:
        raise ResultsError(f"{path}:{line}: {column} '{text}' is not an integer") from None


def read_table(path, columns, optional_last=()):
    """A CSV with the header `columns` (a dict column -> kind), or with the header without
    the trailing `optional_last` columns (files from before those were added: those columns
    are then empty). Returns a dict of arrays, in file order."""
    path = os.fspath(path)
    rows = _rows(path)
    names = list(columns)
    accepted = [names] + [names[:len(names) - i] for i in range(1, len(optional_last) + 1)]
    if not rows or rows[0] not in accepted:
        found = ",".join(rows[0]) if rows else "nothing"
        raise ResultsError(f"{path}: header is '{found}', expected '{','.join(names)}'")
    present = len(rows[0])
    values = {c: [] for c in names}
    for line, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != present:
            raise ResultsError(f"{path}:{line}: {len(row)} fields, expected {present}")
        row = row + [""] * (len(names) - present)
        for column, text in zip(names, row):
            values[column].append(_value(path, line, column, columns[column], text))
    out = {}
    for column in names:
        kind = columns[column]
        dtype = {"s": str, "f": np.float64, "i": np.int64}[kind]
        out[column] = np.array(values[column], dtype=dtype) if values[column] else \
            np.array([], dtype=dtype)
    return out


def read_summary(path):
    return read_table(path, SUMMARY_COLUMNS)


def read_parameters(path):
    """parameters.csv; `plugin` is empty on scenario rows and in files from before issue 15."""
    return read_table(path, PARAMETER_COLUMNS, optional_last=("plugin",))


def read_ranking(path):
    return read_table(path, RANKING_COLUMNS)


def read_overall_ranking(path):
    return read_table(path, OVERALL_RANKING_COLUMNS)


def read_tuning(path):
    return read_table(path, TUNING_COLUMNS)


def read_trace(path):
    """<scenario>/<estimator>.csv or reference.csv as a structured array (TRACE_DTYPE)."""
    path = os.fspath(path)
    rows = _rows(path)
    if not rows or rows[0] not in (list(TRACE_COLUMNS), list(TRACE_COLUMNS[:-1])):
        found = ",".join(rows[0]) if rows else "nothing"
        raise ResultsError(f"{path}: header is '{found}', expected '{','.join(TRACE_COLUMNS)}'")
    width = len(rows[0])
    kinds = ("i", "f", "f", "f", "f", "i", "i")
    columns = [[] for _ in TRACE_COLUMNS]
    for line, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != width:
            raise ResultsError(f"{path}:{line}: {len(row)} fields, expected {width}")
        row = row + [""] * (len(TRACE_COLUMNS) - width)
        for j, text in enumerate(row):
            empty_skip = j == 6 and text == ""
            columns[j].append(-1 if empty_skip else
                              _value(path, line, TRACE_COLUMNS[j], kinds[j], text))
    out = np.zeros(len(columns[0]), dtype=TRACE_DTYPE)
    for name, values in zip(TRACE_COLUMNS, columns):
        out[name] = values
    return out


class Results:
    """One compare output folder: `summary`, `parameters`, `ranking`, `overall_ranking` and
    `tuning` (None where compare wrote none: no reference, no tune), and the traces."""

    def __init__(self, directory):
        self.directory = os.fspath(directory)
        self.summary = read_summary(self._path(SUMMARY))
        self.parameters = read_parameters(self._path(PARAMETERS))
        self.ranking = self._optional(RANKING, read_ranking)
        self.overall_ranking = self._optional(OVERALL_RANKING, read_overall_ranking)
        self.tuning = self._optional(TUNING, read_tuning)

    def _path(self, *parts):
        return os.path.join(self.directory, *parts)

    def _optional(self, name, reader):
        return reader(self._path(name)) if os.path.isfile(self._path(name)) else None

    @property
    def scenarios(self):
        """Scenario names in summary order."""
        return list(dict.fromkeys(self.summary["scenario"].tolist()))

    def estimators(self, scenario):
        """Estimator (variant) names of a scenario in summary order."""
        return [e for s, e in zip(self.summary["scenario"], self.summary["estimator"])
                if s == scenario]

    def parameters_of(self, scenario, estimator=""):
        """{key: value} of an estimator in a scenario ('' for the scenario's own)."""
        p = self.parameters
        return {k: v for s, e, k, v in zip(p["scenario"], p["estimator"], p["key"], p["value"])
                if s == scenario and e == estimator}

    def plugin_of(self, scenario, estimator):
        """The plugin file an estimator came from ('' before issue 15)."""
        p = self.parameters
        for s, e, plugin in zip(p["scenario"], p["estimator"], p["plugin"]):
            if s == scenario and e == estimator:
                return plugin
        raise KeyError(f"no estimator '{estimator}' in scenario '{scenario}'")

    def trace(self, scenario, estimator):
        return read_trace(self._path(scenario, estimator + ".csv"))

    def reference(self, scenario):
        """The reference trace, or None for a run without one."""
        path = self._path(scenario, REFERENCE)
        return read_trace(path) if os.path.isfile(path) else None
