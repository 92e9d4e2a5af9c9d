"""edgestamp from Python: the estimator plugin through its C ABI (ctypes), the replay card of
`compare`, and readers for compare's output. docs/python.md has the API.

    import edgestamp
    plugin = edgestamp.Plugin()                      # $EDGESTAMP_PLUGIN, the build, or the CLI's
    ts = plugin.create("time_stamping", clock_hz=20e6, counts_per_rev=400, skip=3)
    est = ts.run(ticks, counts, sample_ticks, sample_counts)   # unwrapped int64 arrays
    est.velocity, est.acceleration, est.status
"""

from ._abi import (ABI_VERSION, STATUS_BAD_INPUT, STATUS_CALIBRATED, STATUS_CLAMPED,
                   STATUS_EVENTS_LOST, STATUS_STANDSTILL_BOUND, STATUS_VALID, STATUS_WARMING_UP)
from .config import CompareConfig, ConfigError, parse_number
from .plugin import (Estimator, EstimatorError, Plugin, PluginError, Strategy,
                     default_plugin_path, parameter_text)
from .stream import Estimates, SampleStream
from .replay import Replay, ReplayError, read_event_log, read_truth
from .results import (Results, ResultsError, read_overall_ranking, read_parameters, read_ranking,
                      read_summary, read_trace, read_tuning)

__all__ = [
    "ABI_VERSION", "STATUS_BAD_INPUT", "STATUS_CALIBRATED", "STATUS_CLAMPED",
    "STATUS_EVENTS_LOST", "STATUS_STANDSTILL_BOUND", "STATUS_VALID", "STATUS_WARMING_UP",
    "CompareConfig", "ConfigError", "parse_number", "Estimates", "Estimator", "EstimatorError",
    "Plugin", "PluginError", "SampleStream", "Strategy", "default_plugin_path",
    "parameter_text", "Replay", "ReplayError", "read_event_log", "read_truth", "Results",
    "ResultsError", "read_overall_ranking", "read_parameters", "read_ranking", "read_summary",
    "read_trace", "read_tuning",
]
