/*
 * edgestamp card driver ABI: the contract between a counter-card driver and the card node.
 *
 * A driver turns one counter card (a PCIe/EtherCAT counter, a kernel counter device, a
 * simulator, a recorded log) into raw registers, once per controller sample: the time-stamp
 * and counter registers at the sample instant, the events (transitions) latched since the
 * previous sample with their capture-clock time stamps, and how many events its FIFO lost.
 * Everything above it (register decoding, estimators, DDS) is the same for every card.
 *
 * Plain C, in the style of plugin_abi.h: a driver exports exactly one symbol,
 * EDGESTAMP_CARD_ENTRY_POINT, returning a descriptor whose abi_version and struct sizes the
 * host checks before it calls anything. Changing a struct below or the meaning of a field
 * requires bumping EDGESTAMP_CARD_ABI_VERSION (and the entry point's name with it).
 *
 * Rules a driver keeps (docs/plugins.md):
 *  - read() is real-time code: no allocation, no locks the host could wait on, bounded work,
 *    and it returns within timeout_ns (a host-paced driver: at once, with what it has).
 *  - read() never writes more than event_capacity events of an axis; a driver that reports
 *    more is stopped by the host (its memory can no longer be trusted).
 *  - Events lost (FIFO overflow, records the driver could not read) are counted in
 *    overflow_count, never dropped silently: the host flags those estimates EVENTS_LOST.
 *  - Every message is one NUL-terminated line naming the parameter or the cause.
 */
#ifndef EDGESTAMP_CARD_ABI_H
#define EDGESTAMP_CARD_ABI_H

#include <stddef.h>
#include <stdint.h>

#include "edgestamp/plugin_abi.h" /* edgestamp_param */

#ifdef __cplusplus
extern "C" {
#endif

#define EDGESTAMP_CARD_ABI_VERSION 1u
#define EDGESTAMP_CARD_ENTRY_POINT "edgestamp_card_v1"

/* Card flags (edgestamp_card_properties.flags). */
enum {
  /* The card applies skip itself and delivers its register file every sample
   * (EDGESTAMP_SAMPLE_REGISTER_FILE in edgestamp_card_sample.flags). */
  EDGESTAMP_CARD_APPLIES_SKIP = 1u << 0,
  /* read() blocks until the hardware's next sample (or timeout_ns): the card can pace the
   * node (`card.paced_by: driver`). Without it the node calls read() at each sample instant. */
  EDGESTAMP_CARD_PACES = 1u << 1,
  /* read() fills the truth fields (simulators, recordings with ground truth). */
  EDGESTAMP_CARD_HAS_TRUTH = 1u << 2
};

/* What one axis of a card is. Fixed once the card is open. */
typedef struct edgestamp_card_properties {
  uint32_t axis_count;         /* axes the card serves (the same in every axis's properties) */
  uint32_t counter_bits;       /* 16, 32 or 64: the counter register wraps at 2^bits */
  uint32_t timestamp_bits;     /* 16, 32 or 64: the time-stamp register wraps at 2^bits */
  uint32_t fifo_depth;         /* most events read() delivers for this axis per sample, >= 1 */
  uint32_t flags;              /* EDGESTAMP_CARD_* bits */
  uint32_t reserved;           /* 0 */
  double clock_hz;             /* capture clock of every time stamp */
  double rate_hz;              /* controller sample rate the card is read at */
  double counts_per_rev;       /* counts of one revolution (4 x lines for x4 decoding) */
  double initial_position_rad; /* position of the counter's first reading */
} edgestamp_card_properties;

/* One latched transition, raw: both registers wrap at their widths. */
typedef struct edgestamp_card_event {
  uint64_t ticks; /* time-stamp register */
  uint64_t count; /* counter register right after the transition */
} edgestamp_card_event;

/* One axis of one sample. The host owns events[] (event_capacity entries, the axis's
 * fifo_depth) and sets events and event_capacity; the driver writes everything else. */
typedef struct edgestamp_card_sample {
  uint64_t sample_ticks;        /* time-stamp register at the sample instant */
  uint64_t sample_count;        /* counter register at the sample instant */
  edgestamp_card_event* events; /* since the previous sample, oldest first */
  uint32_t event_capacity;      /* set by the host */
  uint32_t event_count;         /* <= event_capacity */
  uint32_t overflow_count;      /* events lost before these (oldest first) */
  uint32_t flags;               /* EDGESTAMP_SAMPLE_* (plugin_abi.h) */
  uint32_t card_skip;           /* with EDGESTAMP_SAMPLE_REGISTER_FILE: the skip applied */
  uint32_t has_truth;           /* 1 when the truth fields below are set */
  double truth_position_rad;
  double truth_velocity_rad_s;
  double truth_acceleration_rad_s2;
} edgestamp_card_sample;

/* What read() returns. */
enum {
  EDGESTAMP_CARD_READ_SAMPLE = 0,    /* every axis filled */
  EDGESTAMP_CARD_READ_END = 1,       /* the source is exhausted (a recording's end) */
  EDGESTAMP_CARD_READ_NO_SAMPLE = 2, /* no sample within timeout_ns: the card is stalled */
  EDGESTAMP_CARD_READ_ERROR = -1     /* failure: the message is in error[] */
};

typedef struct edgestamp_card edgestamp_card; /* opaque instance */

typedef struct edgestamp_card_descriptor {
  uint32_t abi_version; /* EDGESTAMP_CARD_ABI_VERSION the driver was built with */
  uint32_t descriptor_size;
  uint32_t properties_size;
  uint32_t sample_size;
  uint32_t event_size;
  uint32_t param_size;
  const char* driver_name;
  const char* driver_version;
  const char* parameters; /* one line per key: "key  default  range  meaning" */

  /* What a card opened with these parameters reports for `axis`, from the parameters alone:
   * no device is opened, so an estimator host on another machine checks its estimators
   * against the card it will serve. Returns 0, or non-zero with a one-line message. */
  int (*describe)(const edgestamp_param* params, size_t param_count, uint32_t axis,
                  edgestamp_card_properties* properties, char* error, size_t error_size);

  /* Opens the card (the device, the file...). NULL on failure, with a one-line message
   * naming the parameter or the cause. The card reports what describe() reported. */
  edgestamp_card* (*open)(const edgestamp_param* params, size_t param_count, char* error,
                          size_t error_size);
  void (*close)(edgestamp_card* card);

  /* The next sample of every axis: axes[0 .. axis_count), axis_count == properties'. A
   * host-paced card returns at once with what it latched; a card with EDGESTAMP_CARD_PACES
   * waits for its sample, at most timeout_ns. */
  int (*read)(edgestamp_card* card, uint64_t timeout_ns, edgestamp_card_sample* axes,
              uint32_t axis_count, char* error, size_t error_size);

  /* Optional (NULL): one line of the driver's own counters (records read, rejected...),
   * printed by the card node at exit. Returns the length written (at most text_size - 1). */
  size_t (*statistics)(const edgestamp_card* card, char* text, size_t text_size);
} edgestamp_card_descriptor;

typedef const edgestamp_card_descriptor* (*edgestamp_card_entry_fn)(void);

/* For driver authors: marks the entry point exported and C-linked, and declares it, so a
 * definition that does not match this prototype does not compile. */
#ifdef __cplusplus
#define EDGESTAMP_CARD_EXPORT extern "C" __attribute__((visibility("default")))
#else
#define EDGESTAMP_CARD_EXPORT __attribute__((visibility("default")))
#endif
EDGESTAMP_CARD_EXPORT const edgestamp_card_descriptor* edgestamp_card_v1(void);

#ifdef __cplusplus
}
#endif

#endif /* EDGESTAMP_CARD_ABI_H */
