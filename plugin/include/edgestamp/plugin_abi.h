/*
 * edgestamp plugin ABI: the only contract between an estimator plugin and its host.
 *
 * Plain C so that a plugin built by another compiler (or another language) can be loaded.
 * A plugin exports exactly one symbol, EDGESTAMP_PLUGIN_ENTRY_POINT, returning a descriptor.
 * The host checks abi_version and every struct size before it calls anything else, so a
 * plugin built against another version of this header is refused with a clear message
 * instead of corrupting memory.
 *
 * Changing the layout of any struct below, or the meaning of a field, requires bumping
 * EDGESTAMP_ABI_VERSION. The entry point carries the version in its name too, so a
 * future host can look up both the old and the new entry point.
 */
#ifndef EDGESTAMP_PLUGIN_ABI_H
#define EDGESTAMP_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define EDGESTAMP_ABI_VERSION 2u
#define EDGESTAMP_PLUGIN_ENTRY_POINT "edgestamp_plugin_v2"
/* ABI 1's entry point (its descriptor ends at update): the host names it when refusing. */
#define EDGESTAMP_PLUGIN_ENTRY_POINT_V1 "edgestamp_plugin_v1"

/* One quadrature transition, already unwrapped by the host's register decoder. */
typedef struct edgestamp_event {
  int64_t ticks; /* capture-clock time stamp of the transition */
  int64_t count; /* counter value right after the transition */
} edgestamp_event;

/* Sample flags. */
enum {
  /* The card applied skip itself and events[] is its whole register file: the set K of the
   * paper's section 4.2, oldest first, delivered again every sample (the paper's card keeps
   * five such registers). Each event's count is then the edge crossed (the card latches the
   * direction with each transition). */
  EDGESTAMP_SAMPLE_REGISTER_FILE = 1u << 0
};

/* What the estimator sees once per controller sample. */
typedef struct edgestamp_sample {
  int64_t sample_ticks;          /* controller sample instant on the capture clock */
  int64_t sample_count;          /* counter value latched at the sample instant */
  const edgestamp_event* events; /* events since the previous sample, oldest first */
  uint32_t event_count;
  uint32_t overflow_count; /* events the card dropped (oldest first) before these */
  uint32_t flags;          /* EDGESTAMP_SAMPLE_* bits; 0 for a plain event stream */
  uint32_t card_skip;      /* with EDGESTAMP_SAMPLE_REGISTER_FILE: the skip the card applied */
} edgestamp_sample;

/* Status bits of an estimate. */
enum {
  EDGESTAMP_STATUS_VALID = 1u << 0,            /* finite and usable by a controller */
  EDGESTAMP_STATUS_WARMING_UP = 1u << 1,       /* fewer events/samples than configured */
  EDGESTAMP_STATUS_STANDSTILL_BOUND = 1u << 2, /* |v|, |a| bounded: no recent event */
  EDGESTAMP_STATUS_CLAMPED = 1u << 3,          /* position clamped to the count interval */
  EDGESTAMP_STATUS_BAD_INPUT = 1u << 4,        /* input rejected in part or whole */
  EDGESTAMP_STATUS_EVENTS_LOST = 1u << 5,      /* the card reported FIFO overflow */
  EDGESTAMP_STATUS_CALIBRATED = 1u << 6        /* every event used was corrected by a
                                                  converged edge calibration */
};

/* What the estimator returns for one sample; SI units (rad, rad/s, rad/s^2) for rotary axes,
 * or whatever unit rad_per_count is given in. */
typedef struct edgestamp_estimate {
  double position;
  double velocity;
  double acceleration;
  uint32_t status;          /* EDGESTAMP_STATUS_* bits */
  uint32_t events_used;     /* events in the fit (0 for estimators that use none) */
  uint32_t skip;            /* skip sigma in effect for this sample */
  uint32_t events_rejected; /* input events discarded as invalid in this update */
} edgestamp_estimate;

/* Fixed properties of the axis an estimator instance serves. */
typedef struct edgestamp_axis {
  double clock_hz;      /* capture clock frequency of sample_ticks and event ticks */
  double rad_per_count; /* position of one count, e.g. 2*pi / (4 * lines) */
} edgestamp_axis;

/* One configuration parameter, as text so the plugin can name a bad value exactly. */
typedef struct edgestamp_param {
  const char* key;
  const char* value;
} edgestamp_param;

/* Describes one strategy's parameters for listings (`edgestamp plugins`). */
typedef struct edgestamp_strategy_info {
  const char* name;
  const char* summary;
  const char* parameters; /* one line per key: "key  default  range  meaning" */
} edgestamp_strategy_info;

typedef struct edgestamp_estimator edgestamp_estimator; /* opaque instance */

typedef struct edgestamp_plugin_descriptor {
  uint32_t abi_version; /* EDGESTAMP_ABI_VERSION the plugin was built with */
  uint32_t descriptor_size;
  uint32_t event_size;
  uint32_t sample_size;
  uint32_t estimate_size;
  uint32_t axis_size;
  uint32_t param_size;
  uint32_t strategy_count;
  const char* plugin_name;
  const char* plugin_version;
  const edgestamp_strategy_info* strategies; /* strategy_count entries */

  /* Creates and configures an instance. On failure returns NULL and writes a one-line,
   * NUL-terminated message naming the key and its allowed range into error[error_size]. */
  edgestamp_estimator* (*create)(const char* strategy, const edgestamp_axis* axis,
                                 const edgestamp_param* params, size_t param_count, char* error,
                                 size_t error_size);
  void (*destroy)(edgestamp_estimator* estimator);

  /* Forget all history; the next update starts warming up again. Real-time safe. */
  void (*reset)(edgestamp_estimator* estimator);

  /* One controller sample. Real-time safe: no allocation, no locks, bounded work, never
   * throws. Always writes a finite estimate; problems are reported in estimate->status. */
  void (*update)(edgestamp_estimator* estimator, const edgestamp_sample* sample,
                 edgestamp_estimate* estimate);

  /* Learned state (ABI 2), e.g. an edge calibration table: the host keeps it per axis in a
   * file, so the plugin does no file I/O. Neither is real-time.
   *
   * get_state writes min(length, buffer_size) bytes of the instance's state as text (no NUL)
   * into buffer and returns its whole length; 0 when it has learned nothing since it was
   * created or its state was set (nothing to save). A host sizes its buffer by calling it
   * with buffer_size 0. Both may be NULL in a plugin that learns nothing. */
  size_t (*get_state)(const edgestamp_estimator* estimator, char* buffer, size_t buffer_size);
  /* Restores what get_state returned, before the first update. Returns 0, or non-zero with a
   * one-line, NUL-terminated message in error[error_size] (not this strategy's or axis's
   * state, a bad line...); the instance is then unchanged. An instance that keeps no state
   * refuses any non-empty state. */
  int (*set_state)(edgestamp_estimator* estimator, const char* state, size_t state_size,
                   char* error, size_t error_size);
} edgestamp_plugin_descriptor;

typedef const edgestamp_plugin_descriptor* (*edgestamp_plugin_entry_fn)(void);

/* For plugin authors: the entry point, exported with C linkage and default visibility
 * whatever -fvisibility the plugin is built with. Declared here so that a definition with
 * another name or signature fails to compile instead of failing to load:
 *
 *   EDGESTAMP_PLUGIN_EXPORT const edgestamp_plugin_descriptor* edgestamp_plugin_v2(void) {...}
 *
 * The CMake package's edgestamp_add_estimator_plugin() adds the rest (docs/plugins.md). */
#ifdef __cplusplus
#define EDGESTAMP_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))
#else
#define EDGESTAMP_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif
EDGESTAMP_PLUGIN_EXPORT const edgestamp_plugin_descriptor* edgestamp_plugin_v2(void);

#ifdef __cplusplus
}
#endif

#endif /* EDGESTAMP_PLUGIN_ABI_H */
