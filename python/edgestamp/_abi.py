"""ctypes mirror of plugin/include/edgestamp/plugin_abi.h (ABI 2).

Keep in step with the header: the loader compares every size below with the sizes the plugin
reports, so a mismatch is refused at load time instead of corrupting memory. The NumPy dtypes
have the same layout as the structs, so whole arrays of samples and estimates are handed to
the plugin without a copy per sample.
"""

import ctypes

import numpy as np

ABI_VERSION = 2
ENTRY_POINT = "edgestamp_plugin_v2"
ENTRY_POINT_V1 = "edgestamp_plugin_v1"

SAMPLE_REGISTER_FILE = 1 << 0

STATUS_VALID = 1 << 0
STATUS_WARMING_UP = 1 << 1
STATUS_STANDSTILL_BOUND = 1 << 2
STATUS_CLAMPED = 1 << 3
STATUS_BAD_INPUT = 1 << 4
STATUS_EVENTS_LOST = 1 << 5
STATUS_CALIBRATED = 1 << 6


class Event(ctypes.Structure):
    _fields_ = [("ticks", ctypes.c_int64), ("count", ctypes.c_int64)]


class Sample(ctypes.Structure):
    _fields_ = [
        ("sample_ticks", ctypes.c_int64),
        ("sample_count", ctypes.c_int64),
        ("events", ctypes.POINTER(Event)),
        ("event_count", ctypes.c_uint32),
        ("overflow_count", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("card_skip", ctypes.c_uint32),
    ]


class Estimate(ctypes.Structure):
    _fields_ = [
        ("position", ctypes.c_double),
        ("velocity", ctypes.c_double),
        ("acceleration", ctypes.c_double),
        ("status", ctypes.c_uint32),
        ("events_used", ctypes.c_uint32),
        ("skip", ctypes.c_uint32),
        ("events_rejected", ctypes.c_uint32),
    ]


class Axis(ctypes.Structure):
    _fields_ = [("clock_hz", ctypes.c_double), ("rad_per_count", ctypes.c_double)]


class Param(ctypes.Structure):
    _fields_ = [("key", ctypes.c_char_p), ("value", ctypes.c_char_p)]


class StrategyInfo(ctypes.Structure):
    _fields_ = [
        ("name", ctypes.c_char_p),
        ("summary", ctypes.c_char_p),
        ("parameters", ctypes.c_char_p),
    ]


# Function pointers take the instance and the structs as void*: the run loop passes plain
# integer addresses into NumPy arrays, which is several times faster than building ctypes
# objects per sample.
CREATE = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_char_p, ctypes.POINTER(Axis),
                          ctypes.POINTER(Param), ctypes.c_size_t, ctypes.c_char_p,
                          ctypes.c_size_t)
DESTROY = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
RESET = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
UPDATE = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)
GET_STATE = ctypes.CFUNCTYPE(ctypes.c_size_t, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t)
SET_STATE = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t,
                             ctypes.c_char_p, ctypes.c_size_t)


class Descriptor(ctypes.Structure):
    _fields_ = [
        ("abi_version", ctypes.c_uint32),
        ("descriptor_size", ctypes.c_uint32),
        ("event_size", ctypes.c_uint32),
        ("sample_size", ctypes.c_uint32),
        ("estimate_size", ctypes.c_uint32),
        ("axis_size", ctypes.c_uint32),
        ("param_size", ctypes.c_uint32),
        ("strategy_count", ctypes.c_uint32),
        ("plugin_name", ctypes.c_char_p),
        ("plugin_version", ctypes.c_char_p),
        ("strategies", ctypes.POINTER(StrategyInfo)),
        ("create", CREATE),
        ("destroy", DESTROY),
        ("reset", RESET),
        ("update", UPDATE),
        ("get_state", GET_STATE),
        ("set_state", SET_STATE),
    ]


# The sizes the loader checks, in the order and with the names plugin_loader.cpp uses.
STRUCT_SIZES = (
    ("edgestamp_plugin_descriptor", "descriptor_size", ctypes.sizeof(Descriptor)),
    ("edgestamp_event", "event_size", ctypes.sizeof(Event)),
    ("edgestamp_sample", "sample_size", ctypes.sizeof(Sample)),
    ("edgestamp_estimate", "estimate_size", ctypes.sizeof(Estimate)),
    ("edgestamp_axis", "axis_size", ctypes.sizeof(Axis)),
    ("edgestamp_param", "param_size", ctypes.sizeof(Param)),
)

EVENT_DTYPE = np.dtype([("ticks", np.int64), ("count", np.int64)], align=True)
# `events` is a pointer: stored as an unsigned integer of pointer width.
SAMPLE_DTYPE = np.dtype([
    ("sample_ticks", np.int64),
    ("sample_count", np.int64),
    ("events", np.uintp),
    ("event_count", np.uint32),
    ("overflow_count", np.uint32),
    ("flags", np.uint32),
    ("card_skip", np.uint32),
], align=True)
ESTIMATE_DTYPE = np.dtype([
    ("position", np.float64),
    ("velocity", np.float64),
    ("acceleration", np.float64),
    ("status", np.uint32),
    ("events_used", np.uint32),
    ("skip", np.uint32),
    ("events_rejected", np.uint32),
], align=True)


def _check_layouts():
    for dtype, struct in ((EVENT_DTYPE, Event), (SAMPLE_DTYPE, Sample),
                          (ESTIMATE_DTYPE, Estimate)):
        if dtype.itemsize != ctypes.sizeof(struct):
            raise ImportError(f"edgestamp: the NumPy layout of {struct.__name__} "
                              f"({dtype.itemsize} bytes) differs from ctypes' "
                              f"({ctypes.sizeof(struct)} bytes)")
        for name, _ in struct._fields_:
            if dtype.fields[name][1] != getattr(struct, name).offset:
                raise ImportError(f"edgestamp: field {struct.__name__}.{name} is at another "
                                  "offset in NumPy than in ctypes")


_check_layouts()
