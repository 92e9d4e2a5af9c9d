// Helpers for the Linux counter driver's tests: the driver as the card node gets it (dlopen
// of the built module), recorded struct counter_event streams, and a FIFO or file to feed.
#ifndef EDGESTAMP_TESTS_DRIVERS_LINUX_COUNTER_SUPPORT_HPP
#define EDGESTAMP_TESTS_DRIVERS_LINUX_COUNTER_SUPPORT_HPP

#include <dlfcn.h>
#include <fcntl.h>
#include <linux/counter.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "edgestamp/card_abi.h"

namespace edgestamp::test {

inline const edgestamp_card_descriptor* linux_counter_driver() {
  // Loaded once and never unloaded, as the card node keeps a driver for its lifetime.
  static const edgestamp_card_descriptor* descriptor = [] {
    void* library = dlopen(EDGESTAMP_CARD_LINUX_COUNTER, RTLD_NOW | RTLD_LOCAL);
    if (library == nullptr) throw std::runtime_error(dlerror());
    auto entry =
        reinterpret_cast<edgestamp_card_entry_fn>(dlsym(library, EDGESTAMP_CARD_ENTRY_POINT));
    if (entry == nullptr) throw std::runtime_error("no " EDGESTAMP_CARD_ENTRY_POINT);
    return entry();
  }();
  return descriptor;
}

// One struct counter_event; the defaults are the driver's default watch (count 0,
// change_of_state, channel 0).
struct Record {
  std::uint64_t timestamp = 0;
  std::uint64_t value = 0;
  std::uint8_t type = COUNTER_COMPONENT_COUNT;
  std::uint8_t scope = COUNTER_SCOPE_COUNT;
  std::uint8_t parent = 0;
  std::uint8_t event = COUNTER_EVENT_CHANGE_OF_STATE;
  std::uint8_t channel = 0;
  std::uint8_t status = 0;
};

inline std::string bytes_of(const Record& r) {
  counter_event event;
  std::memset(&event, 0, sizeof event);
  event.timestamp = r.timestamp;
  event.value = r.value;
  event.watch.component.type = r.type;
  event.watch.component.scope = r.scope;
  event.watch.component.parent = r.parent;
  event.watch.component.id = 0;
  event.watch.event = r.event;
  event.watch.channel = r.channel;
  event.status = r.status;
  return std::string(reinterpret_cast<const char*>(&event), sizeof event);
}

class Params {
 public:
  Params& set(const std::string& key, const std::string& value) {
    for (auto& entry : entries_) {
      if (entry.first == key) {
        entry.second = value;
        return *this;
      }
    }
    entries_.emplace_back(key, value);
    return *this;
  }
  Params& erase(const std::string& key) {
    std::erase_if(entries_, [&](const auto& entry) { return entry.first == key; });
    return *this;
  }
  Params& append(const std::string& key, const std::string& value) {
    entries_.emplace_back(key, value);
    return *this;
  }
  // Valid until the next change.
  const edgestamp_param* data() {
    view_.clear();
    for (const auto& entry : entries_) view_.push_back({entry.first.c_str(), entry.second.c_str()});
    return view_.data();
  }
  std::size_t size() const { return entries_.size(); }

 private:
  std::vector<std::pair<std::string, std::string>> entries_;
  std::vector<edgestamp_param> view_;
};

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "edgestamp-drv-XXXXXX");
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// An open card, closed at scope exit.
class Card {
 public:
  Card() = default;
  Card(const edgestamp_card_descriptor* driver, Params& params) : driver_(driver) {
    char error[512] = "";
    card_ = driver_->open(params.data(), params.size(), error, sizeof error);
    error_ = error;
  }
  ~Card() {
    if (card_ != nullptr) driver_->close(card_);
  }
  Card(const Card&) = delete;
  Card& operator=(const Card&) = delete;
  edgestamp_card* get() const { return card_; }
  const std::string& error() const { return error_; }
  std::string statistics() const {
    char text[1024] = "";
    driver_->statistics(card_, text, sizeof text);
    return text;
  }

 private:
  const edgestamp_card_descriptor* driver_ = nullptr;
  edgestamp_card* card_ = nullptr;
  std::string error_;
};

// One read(): the result, the sample, and the events it wrote.
struct Reading {
  int result = EDGESTAMP_CARD_READ_ERROR;
  edgestamp_card_sample sample{};
  std::vector<edgestamp_card_event> events;
  std::string error;
  bool wrote_past_capacity = false;
};

inline Reading read_sample(const edgestamp_card_descriptor* driver, const Card& card,
                           std::uint32_t capacity) {
  // Sentinels after the capacity catch a driver writing more than it was given.
  constexpr std::uint64_t kSentinel = 0xdeadbeefcafef00dull;
  std::vector<edgestamp_card_event> buffer(capacity + 8,
                                           edgestamp_card_event{kSentinel, kSentinel});
  Reading reading;
  std::memset(&reading.sample, 0xa5, sizeof reading.sample);
  reading.sample.events = buffer.data();
  reading.sample.event_capacity = capacity;
  char error[512] = "";
  reading.result = driver->read(card.get(), 0, &reading.sample, 1, error, sizeof error);
  reading.error = error;
  for (std::size_t i = capacity; i < buffer.size(); ++i) {
    if (buffer[i].ticks != kSentinel || buffer[i].count != kSentinel) {
      reading.wrote_past_capacity = true;
    }
  }
  if (reading.result == EDGESTAMP_CARD_READ_SAMPLE) {
    const std::uint32_t n = std::min(reading.sample.event_count, capacity);
    reading.events.assign(buffer.begin(), buffer.begin() + n);
  }
  reading.sample.events = nullptr;
  return reading;
}

}  // namespace edgestamp::test

#endif
