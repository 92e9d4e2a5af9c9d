"""Readers of compare's output folder, on a real compare run (the replay logs of
test_replay_bit_for_bit) and on hand-written files for the cases a run does not produce."""

import math

import numpy as np
import pytest

import edgestamp
from test_replay_bit_for_bit import compared  # noqa: F401  (the module's fixture)

NAMES = ["naive", "ts0", "ts3", "tsauto", "tscal", "pll", "edge"]


def test_reads_a_whole_output_folder(compared, plugin_path):  # noqa: F811
    _, out, scenarios = compared
    results = edgestamp.Results(out)
    assert results.scenarios == scenarios
    assert results.estimators("wrap16") == NAMES
    s = results.summary
    assert s["samples"].dtype == np.int64
    assert s["samples"][s["scenario"] == "wrap16"].tolist() == [2001] * 7
    assert s["samples"][s["scenario"] == "fifo32"].tolist() == [1500] * 7
    # Errors only where the scenario has a truth CSV; empty fields read as NaN.
    assert np.isfinite(s["rms_velocity"][s["scenario"] == "wrap16"]).all()
    assert np.isnan(s["rms_velocity"][s["scenario"] == "fifo32"]).all()
    naive = s["rms_velocity"][(s["scenario"] == "wrap16") & (s["estimator"] == "naive")][0]
    ts3 = s["rms_velocity"][(s["scenario"] == "wrap16") & (s["estimator"] == "ts3")][0]
    assert ts3 < naive
    # parameters.csv with its plugin column.
    assert results.parameters_of("wrap16", "ts3")["skip"] == "3"
    assert results.plugin_of("wrap16", "ts3") == plugin_path
    scenario_rows = results.parameters["estimator"] == ""
    assert (results.parameters["plugin"][scenario_rows] == "").all()
    # A ranking only for the scenario with a reference.
    r = results.ranking
    assert set(r["scenario"].tolist()) == {"wrap16"}
    assert r["rank"].tolist() == list(range(1, 8))
    assert set(r["estimator"].tolist()) == set(NAMES)
    assert results.overall_ranking["estimator"].tolist()[0] == r["estimator"][0]
    assert results.tuning is None
    # Traces: the estimator's, and the reference where there is one.
    trace = results.trace("fifo32", "ts3")
    assert trace.dtype == edgestamp.results.TRACE_DTYPE and len(trace) == 1500
    assert trace["sample"].tolist() == list(range(1500))
    assert (trace["skip"] == 3).all()
    reference = results.reference("wrap16")
    assert (reference["skip"] == -1).all() and len(reference) == 2001
    assert reference["velocity"][0] == pytest.approx(2.0 * 4 * math.pi)
    assert results.reference("fifo32") is None


def test_names_with_commas_and_files_from_before_the_plugin_column(tmp_path):
    (tmp_path / "summary.csv").write_text(
        "scenario,estimator,samples,rms_position,rms_velocity,rms_acceleration,max_position,"
        "max_velocity,max_acceleration\n"
        '"A,amplitude_rad=1","ts[events=8,skip=3]",10,1,2,3,4,5,6\n')
    (tmp_path / "parameters.csv").write_text(
        "scenario,estimator,key,value\n"
        '"A,amplitude_rad=1",,amplitude_rad,1\n'
        '"A,amplitude_rad=1","ts[events=8,skip=3]",skip,3\n')
    results = edgestamp.Results(tmp_path)
    assert results.scenarios == ["A,amplitude_rad=1"]
    assert results.estimators("A,amplitude_rad=1") == ["ts[events=8,skip=3]"]
    assert results.summary["max_acceleration"].tolist() == [6.0]
    assert results.parameters_of("A,amplitude_rad=1") == {"amplitude_rad": "1"}
    assert results.plugin_of("A,amplitude_rad=1", "ts[events=8,skip=3]") == ""
    assert results.ranking is None


@pytest.mark.parametrize("text, what", [
    ("scenario,estimator\n", "header is 'scenario,estimator', expected 'scenario,estimator,"
                             "samples,"),
    ("scenario,estimator,samples,rms_position,rms_velocity,rms_acceleration,max_position,"
     "max_velocity,max_acceleration\nA,b,10,1,2\n", ":2: 5 fields, expected 9"),
    ("scenario,estimator,samples,rms_position,rms_velocity,rms_acceleration,max_position,"
     "max_velocity,max_acceleration\nA,b,ten,1,2,3,4,5,6\n", ":2: samples 'ten' is not an "
                                                            "integer"),
    ("scenario,estimator,samples,rms_position,rms_velocity,rms_acceleration,max_position,"
     "max_velocity,max_acceleration\nA,b,1,x,2,3,4,5,6\n", ":2: rms_position 'x' is not a "
                                                          "number"),
])
def test_a_file_not_in_compares_format_is_named_with_its_line(tmp_path, text, what):
    path = tmp_path / "summary.csv"
    path.write_text(text)
    with pytest.raises(edgestamp.ResultsError) as e:
        edgestamp.read_summary(path)
    assert str(e.value).startswith(str(path)) and what in str(e.value)
    with pytest.raises(edgestamp.ResultsError, match="missing"):
        edgestamp.read_trace(tmp_path / "nothing.csv")
