"""Loading an estimator plugin through its C entry point, and running its estimators.

The checks and their messages are those of runtime/core/src/plugin_loader.cpp, so a file the
CLI refuses is refused here with the same line (as PluginError).
"""

import ctypes
import glob
import math
import os
import shutil

import numpy as np

from . import _abi
from ._elf import file_problem
from .stream import Estimates, SampleStream

PLUGIN_FILE = "libedgestamp_estimators.so"
_ERROR_SIZE = 512  # as the C++ host: a plugin writes at most this many bytes of message


class PluginError(Exception):
    """A plugin file was refused: missing, not a shared library, not an edgestamp plugin, or
    built against another plugin_abi.h. The message is the CLI's line without its
    "edgestamp: error: " prefix."""


class EstimatorError(ValueError):
    """The plugin refused to create an estimator (unknown strategy, bad parameter) or to take
    a learned state. `plugin_message` is the plugin's own one-line message."""

    def __init__(self, message, plugin_message=""):
        super().__init__(message)
        self.plugin_message = plugin_message


def _quoted(text):
    return "'" + text + "'"


def _one_line(text):
    text = text.replace("\n", " ").replace("\r", " ")
    return text.rstrip(" ")


def _c_message(buffer):
    raw = bytes(buffer)
    raw = raw[:raw.index(b"\0")] if b"\0" in raw else raw[:-1]
    return _one_line(raw.decode("utf-8", "replace"))


def default_plugin_path():
    """Where Plugin() looks when given no path, first match wins:

    1. $EDGESTAMP_PLUGIN, as the CLI.
    2. The build of the source tree this package lies in: <repo>/build/lib/ (python/ is at the
       top of the repository), so a checkout that ran ./scripts/build needs no setting.
    3. Next to the `edgestamp` executable on PATH, where the CLI itself looks: ../lib/, then
       ../lib/edgestamp/ and ../lib/<multiarch>/edgestamp/ (GNUInstallDirs layouts).

    Raises PluginError naming every place it looked when none has the file."""
    from_env = os.environ.get("EDGESTAMP_PLUGIN", "")
    if from_env:
        return from_env
    looked = []
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = [os.path.join(here, "..", "..", "build", "lib", PLUGIN_FILE)]
    cli = shutil.which("edgestamp")
    if cli:
        prefix = os.path.join(os.path.dirname(os.path.realpath(cli)), "..")
        candidates += [os.path.join(prefix, "lib", PLUGIN_FILE),
                       os.path.join(prefix, "lib", "edgestamp", PLUGIN_FILE)]
        candidates += sorted(glob.glob(os.path.join(prefix, "lib", "*", "edgestamp",
                                                    PLUGIN_FILE)))
    for candidate in candidates:
        candidate = os.path.normpath(candidate)
        looked.append(candidate)
        if os.path.isfile(candidate):
            return candidate
    raise PluginError("no estimator plugin found: set EDGESTAMP_PLUGIN or give the path "
                      "(looked at " + ", ".join(_quoted(p) for p in looked) + ")")


def parameter_text(value):
    """A parameter value as the text the plugin parses, as YAML would have written it:
    booleans true/false, floats in the shortest form that reads back as the same double."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, str):
        return value
    raise TypeError(f"parameter value {value!r}: give a bool, number or string")


class Strategy:
    """One strategy of a plugin: its name, one-line summary and parameter text, one line per
    key ("key  default  range  meaning"), as `edgestamp plugins` prints it."""

    def __init__(self, name, summary, parameters):
        self.name = name
        self.summary = summary
        self.parameters = parameters

    def parameter_lines(self):
        return [line for line in self.parameters.splitlines() if line.strip()]

    def parameter_keys(self):
        return [line.split()[0] for line in self.parameter_lines()]

    def __repr__(self):
        return f"Strategy({self.name!r}, {self.summary!r})"


class Plugin:
    """An estimator plugin file, loaded and checked as the CLI loads it.

    Plugin() takes default_plugin_path(); Plugin(path) that file, used as written (relative to
    the working directory). The library stays loaded for the life of the process (ctypes
    never unloads), so estimators may outlive this object."""

    def __init__(self, path=None):
        self.path = default_plugin_path() if path is None else os.fspath(path)
        problem = file_problem(self.path)
        if problem:
            self._fail(problem)
        # Without a slash dlopen searches the library path instead of opening this file.
        dl_path = self.path if "/" in self.path else "./" + self.path
        try:
            self._library = ctypes.CDLL(dl_path, mode=os.RTLD_NOW | os.RTLD_LOCAL)
        except OSError as e:
            text = str(e)
            if text.startswith(dl_path + ": "):
                text = text[len(dl_path) + 2:]
            self._fail("not a loadable shared library: " + _one_line(text))
        self._descriptor = self._call_entry_point()
        self._validate()
        d = self._descriptor
        self.name = d.plugin_name.decode("utf-8", "replace")
        self.version = d.plugin_version.decode("utf-8", "replace")
        self.abi_version = d.abi_version
        self.strategies = {}
        for i in range(d.strategy_count):
            s = d.strategies[i]
            strategy = Strategy(s.name.decode(), s.summary.decode("utf-8", "replace"),
                                s.parameters.decode("utf-8", "replace"))
            self.strategies[strategy.name] = strategy

    def _fail(self, what):
        raise PluginError(f"plugin {_quoted(self.path)}: {what}") from None

    def _symbol(self, name):
        try:
            return getattr(self._library, name)
        except AttributeError:
            return None

    def _call_entry_point(self):
        entry = self._symbol(_abi.ENTRY_POINT)
        if entry is None and self._symbol(_abi.ENTRY_POINT_V1) is not None:
            raise PluginError(
                f"plugin {_quoted(self.path)} was built for edgestamp ABI 1 "
                f"({_abi.ENTRY_POINT_V1}), this host speaks ABI {_abi.ABI_VERSION}: rebuild "
                "it against this plugin_abi.h")
        if entry is None:
            self._fail(f"no symbol {_quoted(_abi.ENTRY_POINT)}: not an edgestamp plugin")
        entry.restype = ctypes.c_void_p
        entry.argtypes = []
        address = entry()
        if not address:
            self._fail(f"{_quoted(_abi.ENTRY_POINT)} returned no descriptor")
        # Nothing but abi_version may be read before it matches: a plugin of another ABI may
        # have a shorter descriptor. descriptor_size next, as it guards every later field.
        version = ctypes.cast(address, ctypes.POINTER(ctypes.c_uint32))[0]
        if version != _abi.ABI_VERSION:
            raise PluginError(f"plugin {_quoted(self.path)} was built for edgestamp ABI "
                              f"{version}, this host speaks ABI {_abi.ABI_VERSION}")
        size = ctypes.cast(address, ctypes.POINTER(ctypes.c_uint32))[1]
        self._check_size("edgestamp_plugin_descriptor", size, ctypes.sizeof(_abi.Descriptor))
        return ctypes.cast(address, ctypes.POINTER(_abi.Descriptor)).contents

    def _check_size(self, name, plugin_size, host_size):
        if plugin_size != host_size:
            self._fail(f"struct {name} is {plugin_size} bytes in the plugin but {host_size} "
                       "bytes in this host (built against another plugin_abi.h)")

    def _require(self, present, field):
        if not present:
            self._fail("descriptor has no " + field)

    def _validate(self):
        d = self._descriptor
        for name, field, host_size in _abi.STRUCT_SIZES[1:]:
            self._check_size(name, getattr(d, field), host_size)
        # c_char_p reads NULL as None (and "" as b"", which is present).
        self._require(d.plugin_name is not None, "plugin_name")
        self._require(d.plugin_version is not None, "plugin_version")
        self._require(bool(d.create), "create function")
        self._require(bool(d.destroy), "destroy function")
        self._require(bool(d.reset), "reset function")
        self._require(bool(d.update), "update function")
        self._require(d.strategy_count == 0 or bool(d.strategies), "strategies array")
        for i in range(d.strategy_count):
            s = d.strategies[i]
            which = f"strategy {i}"
            self._require(s.name is not None, which + " name")
            self._require(s.summary is not None, which + " summary")
            self._require(s.parameters is not None, which + " parameters text")

    def strategy_names(self):
        return list(self.strategies)

    def create(self, strategy, clock_hz, rad_per_count=None, counts_per_rev=None, name=None,
               parameters=None, **kwargs):
        """A new estimator of `strategy` for an axis with capture clock `clock_hz` and a count
        of `rad_per_count` (or 2 pi / `counts_per_rev`, as compare computes it). Parameters as
        a dict and/or keywords, values as bool, number or text. `name` only labels messages
        (default: the strategy). Raises EstimatorError with the plugin's one-line message."""
        name = strategy if name is None else name
        if strategy not in self.strategies:
            offers = ", ".join(self.strategies) or "none"
            raise EstimatorError(f"estimator {_quoted(name)}: unknown strategy "
                                 f"{_quoted(strategy)} (plugin {_quoted(self.path)} offers: "
                                 f"{offers})")
        if (rad_per_count is None) == (counts_per_rev is None):
            raise TypeError("give exactly one of rad_per_count and counts_per_rev")
        if rad_per_count is None:
            rad_per_count = 2.0 * math.pi / float(counts_per_rev)  # as estimator_axis()
        params = dict(parameters or {})
        params.update(kwargs)
        texts = [(k.encode(), parameter_text(v).encode()) for k, v in params.items()]
        array = (_abi.Param * max(len(texts), 1))()
        for i, (key, value) in enumerate(texts):
            array[i].key = key
            array[i].value = value
        axis = _abi.Axis(float(clock_hz), float(rad_per_count))
        error = ctypes.create_string_buffer(_ERROR_SIZE)
        handle = self._descriptor.create(strategy.encode(), ctypes.byref(axis), array,
                                         len(texts), error, _ERROR_SIZE)
        if not handle:
            message = _c_message(error) or "the plugin refused to create it and gave no reason"
            raise EstimatorError(f"estimator {_quoted(name)} ({strategy}): {message}", message)
        return Estimator(self, handle, name, strategy, axis.clock_hz, axis.rad_per_count,
                         {k: parameter_text(v) for k, v in params.items()})

    def __repr__(self):
        return f"Plugin({self.path!r}: {self.name} {self.version}, ABI {self.abi_version})"


class Estimator:
    """One estimator instance (one axis). Use run() over arrays, or update() per sample."""

    def __init__(self, plugin, handle, name, strategy, clock_hz, rad_per_count, parameters):
        self.plugin = plugin  # keeps the descriptor referenced while the instance lives
        self._d = plugin._descriptor
        self._handle = handle
        self.name = name
        self.strategy = strategy
        self.clock_hz = clock_hz
        self.rad_per_count = rad_per_count
        self.parameters = parameters

    def close(self):
        """Destroys the instance now (otherwise when it is garbage collected)."""
        if self._handle:
            self._d.destroy(self._handle)
            self._handle = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the descriptor may already be gone
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _live(self):
        if not self._handle:
            raise ValueError(f"estimator {_quoted(self.name)} is closed")
        return self._handle

    def reset(self):
        """Forget all history: the next update warms up again."""
        self._d.reset(self._live())

    def get_state(self):
        """The learned state (e.g. an edge calibration table) as text; '' when nothing was
        learned since creation or set_state(), or the plugin learns nothing."""
        handle = self._live()
        if not self._d.get_state:
            return ""
        size = self._d.get_state(handle, None, 0)
        buffer = ctypes.create_string_buffer(max(size, 1))
        written = self._d.get_state(handle, buffer, size)
        return buffer.raw[:min(written, size)].decode("utf-8", "replace")

    def set_state(self, state):
        """Restores what get_state() returned, before the first update; EstimatorError with the
        plugin's one-line reason when it refuses (the instance is then unchanged)."""
        handle = self._live()
        data = state.encode() if isinstance(state, str) else bytes(state)
        if not self._d.set_state:
            if data:
                raise EstimatorError(f"estimator {_quoted(self.name)} ({self.strategy}): the "
                                     "plugin keeps no learned state",
                                     "the plugin keeps no learned state")
            return
        error = ctypes.create_string_buffer(_ERROR_SIZE)
        if self._d.set_state(handle, data, len(data), error, _ERROR_SIZE) != 0:
            message = _c_message(error) or "the plugin refused the state and gave no reason"
            raise EstimatorError(f"estimator {_quoted(self.name)} ({self.strategy}): {message}",
                                 message)

    def update(self, sample_ticks, sample_count, event_ticks=(), event_counts=(),
               overflow_count=0, flags=0, card_skip=0):
        """One controller sample: its instant and counter (unwrapped int64) and the events
        since the previous sample, oldest first. Returns an Estimates of length 1."""
        ticks = np.asarray(event_ticks, dtype=np.int64)
        counts = np.asarray(event_counts, dtype=np.int64)
        samples = SampleStream.from_samples([sample_ticks], [sample_count], ticks, counts,
                                            [0, len(ticks)], [overflow_count], flags, card_skip)
        return self.run_stream(samples)

    def run(self, ticks, counts, sample_ticks, sample_counts):
        """Runs over a whole recording in the unwrapped form: events `ticks`, `counts` (int64,
        time order) and the sample instants `sample_ticks` (increasing) with the counter
        `sample_counts` latched there. Events are assigned as the replay card does: sample k
        takes those with sample_ticks[k-1] < ticks <= sample_ticks[k], sample 0 everything up
        to its instant; events after the last sample are not used and are counted in the
        result's `events_after_last_sample`. Returns an Estimates."""
        stream = SampleStream.from_unwrapped(ticks, counts, sample_ticks, sample_counts)
        return self.run_stream(stream)

    def run_stream(self, stream, position_offset_rad=None):
        """Runs over a SampleStream (see edgestamp.replay), continuing from the estimator's
        current history; adds `position_offset_rad` to every position when given, as the
        host's chain puts estimates in the card's frame (it adds even 0.0, which turns a -0.0
        into 0.0: so does this)."""
        handle = self._live()
        update = self._d.update
        out = np.zeros(len(stream.samples), dtype=_abi.ESTIMATE_DTYPE)
        # The sample structs point into stream.events: both arrays stay referenced here.
        samples = stream.bind()
        sample_base = samples.ctypes.data
        out_base = out.ctypes.data
        sample_size = _abi.SAMPLE_DTYPE.itemsize
        estimate_size = _abi.ESTIMATE_DTYPE.itemsize
        for k in range(len(samples)):
            update(handle, sample_base + k * sample_size, out_base + k * estimate_size)
        if position_offset_rad is not None:
            out["position"] += position_offset_rad  # one IEEE addition, as AxisChain::update
        return Estimates(out, stream)

    def __repr__(self):
        return f"Estimator({self.name!r}, {self.strategy!r}, {self.parameters})"
