// The Linux Generic Counter driver's C entry point: a /dev/counterN character device, or a
// FIFO or file holding the same struct counter_event records, as one card axis (card_abi.h,
// docs/plugins.md). Host-paced: read() never blocks; it takes what has arrived.
#include <fcntl.h>
#include <linux/counter.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>

#include "edgestamp/card_abi.h"
#include "event_stream.hpp"
#include "settings.hpp"

#ifndef EDGESTAMP_DRIVER_VERSION
#define EDGESTAMP_DRIVER_VERSION "0"
#endif

namespace edgestamp::linux_counter {
namespace {

enum class Source { kDevice, kFifo, kFile };

void write_error(char* error, std::size_t size, const char* text) {
  if (error == nullptr || size == 0) return;
  std::snprintf(error, size, "%s", text);
}

const char* event_name(std::uint8_t event) {
  switch (event) {
    case COUNTER_EVENT_OVERFLOW:
      return "overflow";
    case COUNTER_EVENT_UNDERFLOW:
      return "underflow";
    case COUNTER_EVENT_OVERFLOW_UNDERFLOW:
      return "overflow_underflow";
    case COUNTER_EVENT_THRESHOLD:
      return "threshold";
    case COUNTER_EVENT_INDEX:
      return "index";
    case COUNTER_EVENT_CHANGE_OF_STATE:
      return "change_of_state";
    case COUNTER_EVENT_CAPTURE:
      return "capture";
    default:
      return "a number";
  }
}

struct Card {
  Card(const Settings& s, int descriptor, Source kind, bool watching)
      : settings(s), fd(descriptor), source(kind), watch_added(watching), stream(s) {}

  Settings settings;
  int fd;
  Source source;
  bool watch_added;
  EventStream stream;
  bool end = false;        // the source said end of file
  bool data_seen = false;  // a FIFO at EOF before its writer wrote anything is not ended
};

// The Count's value now, from sysfs: a counter character device /dev/counterN is the device
// counterN itself, so /sys/dev/char/MAJOR:MINOR is its directory (Documentation/ABI/testing/
// sysfs-bus-counter: countY/count). Read after the events are enabled, so every edge after
// this reading has an event. False on failure, with the message in `error`.
bool read_sysfs_count(const struct stat& info, unsigned count, std::uint64_t& value,
                      std::string& error) {
  char path[128];
  std::snprintf(path, sizeof path, "/sys/dev/char/%u:%u/count%u/count", major(info.st_rdev),
                minor(info.st_rdev), count);
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  char text[32] = "";
  const ssize_t got = fd >= 0 ? ::read(fd, text, sizeof text - 1) : -1;
  const int cause = errno;
  if (fd >= 0) ::close(fd);
  if (got <= 0) {
    error = std::string("initial_count: sysfs: cannot read ") + path + ": " +
            (got == 0 ? "empty" : std::strerror(cause)) + " (give the count as a number)";
    return false;
  }
  text[got] = '\0';
  char* end = nullptr;
  errno = 0;
  value = std::strtoull(text, &end, 10);
  if (errno != 0 || end == text || (*end != '\n' && *end != '\0')) {
    error = std::string("initial_count: sysfs: ") + path + " holds no count";
    return false;
  }
  return true;
}

std::uint64_t monotonic_now() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::uint64_t>(now.tv_sec) * 1000000000u +
         static_cast<std::uint64_t>(now.tv_nsec);
}

// Reads what has arrived, at most a few FIFOs' worth, never waiting. 0, or -1 with errno.
int pump(Card& card) {
  EventStream& stream = card.stream;
  stream.parse();
  // Bounded work per sample: a source that delivers more (a file of old events read with
  // the monotonic clock, /dev/zero) is read on in the next samples.
  const std::size_t budget = kRecordSize * (4 * std::size_t{card.settings.fifo_depth} + 64);
  std::size_t taken = 0;
  int interrupted = 0;
  while (!card.end && !stream.holding() && taken < budget) {
    std::size_t room = 0;
    std::uint8_t* where = stream.free_space(card.source == Source::kDevice, room);
    room = std::min(room, budget - taken);
    if (card.source == Source::kDevice) room -= room % kRecordSize;
    if (room == 0) break;
    const ssize_t got = ::read(card.fd, where, room);
    if (got < 0) {
      if (errno == EINTR && ++interrupted < 3) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) break;
      return -1;
    }
    if (got == 0) {
      // A FIFO reads as end of file until its writer opens it, too.
      if (card.source != Source::kFifo || card.data_seen) card.end = true;
      break;
    }
    card.data_seen = true;
    taken += static_cast<std::size_t>(got);
    stream.commit(static_cast<std::size_t>(got));
    stream.parse();
  }
  if (card.end) stream.end_of_stream();
  return 0;
}

int describe(const edgestamp_param* params, size_t param_count, uint32_t axis,
             edgestamp_card_properties* properties, char* error, size_t error_size) {
  try {
    Settings settings;
    std::string message;
    if (!parse_settings(params, param_count, settings, message)) {
      write_error(error, error_size, message.c_str());
      return 1;
    }
    if (axis != 0) {
      message = "axis " + std::to_string(axis) + ": linux_counter serves one axis (axis 0)";
      write_error(error, error_size, message.c_str());
      return 1;
    }
    if (properties == nullptr) {
      write_error(error, error_size, "describe: null properties");
      return 1;
    }
    *properties = properties_of(settings);
    return 0;
  } catch (const std::exception& e) {
    write_error(error, error_size, e.what());
  } catch (...) {
    write_error(error, error_size, "describe: unknown failure");
  }
  return 1;
}

edgestamp_card* open_card(const edgestamp_param* params, size_t param_count, char* error,
                          size_t error_size) {
  int fd = -1;
  try {
    Settings settings;
    std::string message;
    if (!parse_settings(params, param_count, settings, message)) {
      write_error(error, error_size, message.c_str());
      return nullptr;
    }
    const std::string& path = settings.device;
    // O_NONBLOCK: a FIFO without a writer, a device without events, never block open or read.
    fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) {
      const int cause = errno;
      message = "device: " + path + ": cannot open: " + std::strerror(cause);
      if (cause == EBUSY) message += " (the kernel lets one process read a counter device)";
      write_error(error, error_size, message.c_str());
      return nullptr;
    }
    struct stat info {};
    if (fstat(fd, &info) != 0) {
      message = "device: " + path + ": cannot stat: " + std::strerror(errno);
      write_error(error, error_size, message.c_str());
      ::close(fd);
      return nullptr;
    }
    Source source = Source::kFile;
    if (S_ISCHR(info.st_mode)) {
      source = Source::kDevice;
    } else if (S_ISFIFO(info.st_mode)) {
      source = Source::kFifo;
    } else if (!S_ISREG(info.st_mode)) {
      const char* what = S_ISDIR(info.st_mode)   ? "a directory"
                         : S_ISBLK(info.st_mode) ? "a block device"
                                                 : "a socket or other special file";
      message = "device: " + path + ": is " + what +
                ", not a counter character device, a FIFO or a file of recorded events";
      write_error(error, error_size, message.c_str());
      ::close(fd);
      return nullptr;
    }
    if (settings.watch == Watch::kOn && source != Source::kDevice) {
      message = "watch: on: " + path +
                " is not a character device (a FIFO or file is a recorded stream: watch auto "
                "or off)";
      write_error(error, error_size, message.c_str());
      ::close(fd);
      return nullptr;
    }
    const bool add_watch = settings.watch == Watch::kOn ||
                           (settings.watch == Watch::kAuto && source == Source::kDevice);
    if (add_watch) {
      counter_watch watch{};
      watch.component.type = COUNTER_COMPONENT_COUNT;
      watch.component.scope = COUNTER_SCOPE_COUNT;
      watch.component.parent = settings.count;
      watch.component.id = 0;
      watch.event = settings.event;
      watch.channel = settings.channel;
      const char* step = "COUNTER_ADD_WATCH_IOCTL";
      int result = ioctl(fd, COUNTER_ADD_WATCH_IOCTL, &watch);
      if (result == 0) {
        step = "COUNTER_ENABLE_EVENTS_IOCTL";
        result = ioctl(fd, COUNTER_ENABLE_EVENTS_IOCTL);
      }
      if (result != 0) {
        char text[512];
        std::snprintf(text, sizeof text,
                      "device: %s: %s (count %u, event %s (%u), channel %u): %s: not a Generic "
                      "Counter device, or it has no such count, event or channel",
                      path.c_str(), step, unsigned{settings.count}, event_name(settings.event),
                      unsigned{settings.event}, unsigned{settings.channel}, std::strerror(errno));
        write_error(error, error_size, text);
        ::close(fd);
        return nullptr;
      }
    }
    if (settings.initial_count_from_sysfs) {
      if (source != Source::kDevice) {
        message = "initial_count: sysfs: " + path + " is not a character device";
        write_error(error, error_size, message.c_str());
        ::close(fd);
        return nullptr;
      }
      std::uint64_t now = 0;
      if (!read_sysfs_count(info, settings.count, now, message)) {
        write_error(error, error_size, message.c_str());
        ::close(fd);
        return nullptr;
      }
      settings.initial_count = now & settings.counter_mask();
    }
    auto card = std::make_unique<Card>(settings, fd, source, add_watch);
    fd = -1;
    return reinterpret_cast<edgestamp_card*>(card.release());
  } catch (const std::bad_alloc&) {
    write_error(error, error_size, "linux_counter: out of memory opening the card");
  } catch (const std::exception& e) {
    write_error(error, error_size, e.what());
  } catch (...) {
    write_error(error, error_size, "linux_counter: unknown failure opening the card");
  }
  if (fd >= 0) ::close(fd);
  return nullptr;
}

void close_card(edgestamp_card* handle) {
  if (handle == nullptr) return;
  Card* card = reinterpret_cast<Card*>(handle);
  // The kernel disables the events on release too; asking first keeps its FIFO quiet.
  if (card->watch_added) ioctl(card->fd, COUNTER_DISABLE_EVENTS_IOCTL);
  ::close(card->fd);
  delete card;
}

int read_card(edgestamp_card* handle, uint64_t /*timeout_ns: host-paced, never waits*/,
              edgestamp_card_sample* axes, uint32_t axis_count, char* error, size_t error_size) {
  try {
    if (handle == nullptr || axes == nullptr) {
      write_error(error, error_size, "read: null card or samples");
      return EDGESTAMP_CARD_READ_ERROR;
    }
    if (axis_count != 1) {
      char text[96];
      std::snprintf(text, sizeof text, "read: axis_count %" PRIu32 ": this card has 1 axis",
                    axis_count);
      write_error(error, error_size, text);
      return EDGESTAMP_CARD_READ_ERROR;
    }
    if (axes[0].events == nullptr && axes[0].event_capacity > 0) {
      write_error(error, error_size, "read: null events with a non-zero event_capacity");
      return EDGESTAMP_CARD_READ_ERROR;
    }
    Card& card = *reinterpret_cast<Card*>(handle);
    card.stream.begin_sample(monotonic_now());
    if (pump(card) != 0) {
      char text[512];
      std::snprintf(text, sizeof text, "device: %s: read failed: %s", card.settings.device.c_str(),
                    std::strerror(errno));
      write_error(error, error_size, text);
      return EDGESTAMP_CARD_READ_ERROR;
    }
    // The stream clock starts at the first event; before it there is no sample to give.
    if (!card.stream.instant_known()) {
      return card.end ? EDGESTAMP_CARD_READ_END : EDGESTAMP_CARD_READ_NO_SAMPLE;
    }
    if (card.end && card.stream.drained()) return EDGESTAMP_CARD_READ_END;
    card.stream.deliver(axes[0]);
    return EDGESTAMP_CARD_READ_SAMPLE;
  } catch (...) {
    write_error(error, error_size, "read: unexpected failure");
  }
  return EDGESTAMP_CARD_READ_ERROR;
}

size_t statistics(const edgestamp_card* handle, char* text, size_t text_size) {
  if (handle == nullptr || text == nullptr || text_size == 0) return 0;
  const Card& card = *reinterpret_cast<const Card*>(handle);
  const StreamStats& s = card.stream.stats();
  const int written = std::snprintf(
      text, text_size,
      "linux_counter %s: %" PRIu64 " samples, %" PRIu64 " records, %" PRIu64
      " events delivered, %" PRIu64 " rejected (foreign watch %" PRIu64 ", status %" PRIu64
      ", backwards %" PRIu64 "), %" PRIu64 " garbage bytes in %" PRIu64 " spans, %" PRIu64
      " short reads, %" PRIu64 " dropped over fifo_depth, %" PRIu64 " inferred lost%s",
      card.settings.device.c_str(), s.samples, s.records, s.events,
      s.foreign_watch + s.bad_status + s.backwards, s.foreign_watch, s.bad_status, s.backwards,
      s.garbage_bytes, s.garbage_spans, s.short_reads, s.dropped, s.inferred_lost,
      card.end ? ", ended" : "");
  if (written < 0) return 0;
  return std::min(static_cast<std::size_t>(written), text_size - 1);
}

const edgestamp_card_descriptor kDescriptor = {
    EDGESTAMP_CARD_ABI_VERSION,
    sizeof(edgestamp_card_descriptor),
    sizeof(edgestamp_card_properties),
    sizeof(edgestamp_card_sample),
    sizeof(edgestamp_card_event),
    sizeof(edgestamp_param),
    "linux_counter",
    EDGESTAMP_DRIVER_VERSION,
    kParameterHelp,
    describe,
    open_card,
    close_card,
    read_card,
    statistics,
};

}  // namespace
}  // namespace edgestamp::linux_counter

EDGESTAMP_CARD_EXPORT const edgestamp_card_descriptor* edgestamp_card_v1(void) {
  return &edgestamp::linux_counter::kDescriptor;
}
