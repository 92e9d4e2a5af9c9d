// An open card read through its driver's descriptor, and each of its axes as a CounterCard.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>

#include "edgestamp/core/card_driver.hpp"
#include "edgestamp/core/error.hpp"
#include "in_tree_driver.hpp"
#include "shared_library.hpp"

namespace edgestamp {
namespace {

enum class ReadResult { kSample, kEnd, kStalled };

// One open card. Every axis reads through it; the first axis that wants a sample no other
// axis has taken yet reads the next sample of all of them, so a multi-axis card is read
// once per period, whichever order the axes are asked in.
class CardSession {
 public:
  CardSession(std::string name, const edgestamp_card_descriptor& descriptor, edgestamp_card* handle,
              std::vector<DriverAxisProperties> axes, std::uint64_t timeout_ns,
              std::shared_ptr<const void> keep_alive)
      : name_(std::move(name)),
        descriptor_(descriptor),
        handle_(handle),
        timeout_ns_(timeout_ns),
        keep_alive_(std::move(keep_alive)) {
    for (const DriverAxisProperties& p : axes) {
      Axis& axis = axes_.emplace_back();
      axis.properties = p;
      axis.events.resize(p.card.fifo_depth);
    }
    samples_.resize(axes_.size());
  }
  ~CardSession() { descriptor_.close(handle_); }
  CardSession(const CardSession&) = delete;
  CardSession& operator=(const CardSession&) = delete;

  const DriverAxisProperties& properties(std::uint32_t axis) const {
    return axes_[axis].properties;
  }

  // The next sample of `axis` into `out`: reads the card if this axis has taken the last one.
  ReadResult next(std::uint32_t axis, RawBatch& out) {
    Axis& a = axes_[axis];
    if (a.taken == reads_) {
      if (ended_) return ReadResult::kEnd;
      const ReadResult result = read_all();
      if (result != ReadResult::kSample) return result;
    }
    ++a.taken;
    const edgestamp_card_sample& s = samples_[axis];
    out.sample_ticks_raw = s.sample_ticks;
    out.sample_count_raw = s.sample_count;
    out.events.resize(s.event_count);  // within the capacity reserved at the first sample
    for (std::uint32_t i = 0; i < s.event_count; ++i) {
      out.events[i] = {a.events[i].ticks, a.events[i].count};
    }
    out.overflow_count = s.overflow_count;
    out.sample_flags = s.flags;
    out.card_skip = s.card_skip;
    const bool truth = s.has_truth == 1 && std::isfinite(s.truth_position_rad) &&
                       std::isfinite(s.truth_velocity_rad_s) &&
                       std::isfinite(s.truth_acceleration_rad_s2);
    if (truth) {
      out.truth =
          TruthSample{s.truth_position_rad, s.truth_velocity_rad_s, s.truth_acceleration_rad_s2};
    } else {
      out.truth.reset();
    }
    return ReadResult::kSample;
  }

  std::string statistics() const {
    if (descriptor_.statistics == nullptr) return {};
    std::array<char, 512> text{};
    const std::size_t n = descriptor_.statistics(handle_, text.data(), text.size());
    text.back() = '\0';
    return one_line(std::string(text.data(), std::min(n, text.size() - 1)));
  }

  const std::string& name() const { return name_; }

 private:
  struct Axis {
    DriverAxisProperties properties;
    std::vector<edgestamp_card_event> events;  // fifo_depth entries, the driver writes them
    std::uint64_t taken = 0;                   // samples this axis has taken
  };

  [[noreturn]] void broken(const std::string& what) const {
    // While the card runs: its input was fine, the driver failed (exit 1, not 2).
    throw RuntimeFailure("card driver " + quoted(name_) + ": " + what + " (card_abi.h): stopping");
  }

  ReadResult read_all() {
    for (std::size_t i = 0; i < axes_.size(); ++i) {
      samples_[i] = edgestamp_card_sample{};
      samples_[i].events = axes_[i].events.data();
      samples_[i].event_capacity = static_cast<std::uint32_t>(axes_[i].events.size());
    }
    std::array<char, 512> error{};
    const int result =
        descriptor_.read(handle_, timeout_ns_, samples_.data(),
                         static_cast<std::uint32_t>(samples_.size()), error.data(), error.size());
    if (result == EDGESTAMP_CARD_READ_END) {
      ended_ = true;
      return ReadResult::kEnd;
    }
    if (result == EDGESTAMP_CARD_READ_NO_SAMPLE) return ReadResult::kStalled;
    if (result == EDGESTAMP_CARD_READ_ERROR) {
      error.back() = '\0';
      const std::string message = one_line(error.data());
      throw RuntimeFailure("card driver " + quoted(name_) +
                           ": read failed: " + (message.empty() ? "no reason given" : message));
    }
    if (result != EDGESTAMP_CARD_READ_SAMPLE) {
      broken("read() returned " + std::to_string(result));
    }
    for (std::size_t i = 0; i < axes_.size(); ++i) check(static_cast<std::uint32_t>(i));
    ++reads_;
    return ReadResult::kSample;
  }

  // What a read wrote is checked before anything uses it: a driver that wrote past the
  // buffer it was given may have corrupted memory, so it is stopped, not trusted further.
  void check(std::uint32_t axis) const {
    const edgestamp_card_sample& s = samples_[axis];
    const std::string which = "axis " + std::to_string(axis) + ": ";
    if (s.events != axes_[axis].events.data() || s.event_capacity != axes_[axis].events.size()) {
      broken(which + "read() changed the host's event buffer");
    }
    if (s.event_count > s.event_capacity) {
      broken(which + "read() reported " + std::to_string(s.event_count) +
             " events, but the FIFO it described holds " + std::to_string(s.event_capacity) +
             " (fifo_depth)");
    }
    constexpr std::uint32_t kKnownSampleFlags = EDGESTAMP_SAMPLE_REGISTER_FILE;
    if ((s.flags & ~kKnownSampleFlags) != 0) {
      broken(which + "unknown sample flags " + std::to_string(s.flags & ~kKnownSampleFlags));
    }
    if ((s.flags & EDGESTAMP_SAMPLE_REGISTER_FILE) != 0 &&
        !axes_[axis].properties.card.delivers_register_file) {
      broken(which + "a register file from a card that does not apply skip");
    }
  }

  std::string name_;
  const edgestamp_card_descriptor& descriptor_;
  edgestamp_card* handle_;
  std::uint64_t timeout_ns_;
  std::shared_ptr<const void> keep_alive_;  // the library whose code handle_ runs
  std::vector<Axis> axes_;
  std::vector<edgestamp_card_sample> samples_;
  std::uint64_t reads_ = 0;
  bool ended_ = false;
};

// One axis of a session, as the card node and compare see every card.
class DriverCard final : public CounterCard {
 public:
  DriverCard(std::shared_ptr<CardSession> session, std::uint32_t axis,
             std::unique_ptr<CounterCard> in_tree, std::uint64_t max_samples)
      : in_tree_(std::move(in_tree)),
        session_(std::move(session)),
        axis_(axis),
        max_samples_(max_samples) {}

  const CardProperties& properties() const override {
    return in_tree_ ? in_tree_->properties() : session_->properties(axis_).card;
  }

  bool next(RawBatch& batch) override {
    // Reserved once, so that no later sample allocates.
    if (batch.events.capacity() < properties().fifo_depth) {
      batch.events.reserve(properties().fifo_depth);
    }
    if (max_samples_ != 0 && samples_ >= max_samples_) {
      stalled_ = false;
      return false;
    }
    const ReadResult result = session_->next(axis_, batch);
    stalled_ = result == ReadResult::kStalled;
    if (result != ReadResult::kSample) return false;
    batch.sequence = samples_;
    batch.t_s = static_cast<double>(samples_) / properties().rate_hz;
    ++samples_;
    return true;
  }

  bool stalled() const override { return stalled_; }
  std::optional<std::uint64_t> total_samples() const override {
    if (in_tree_) return in_tree_->total_samples();
    return max_samples_ != 0 ? std::optional<std::uint64_t>(max_samples_) : std::nullopt;
  }
  const CounterCard& underlying() const override {
    if (in_tree_) return *in_tree_;
    return *this;
  }
  std::string statistics() const override { return session_->statistics(); }

 private:
  // An in-tree card's object lives here, so the session's adapter can read it and compare
  // can ask it what only it knows (its encoder's edge table). Declared first: it outlives
  // the session that reads it.
  std::unique_ptr<CounterCard> in_tree_;
  std::shared_ptr<CardSession> session_;
  std::uint32_t axis_;
  std::uint64_t max_samples_;
  std::uint64_t samples_ = 0;
  bool stalled_ = false;
};

std::vector<edgestamp_param> c_params(const std::vector<Parameter>& parameters) {
  std::vector<edgestamp_param> params;
  params.reserve(parameters.size());
  for (const Parameter& p : parameters) params.push_back({p.key.c_str(), p.value.c_str()});
  return params;
}

std::string session_key(const CardDriverLibrary& library, const std::vector<Parameter>& params,
                        bool paced) {
  std::string key = std::to_string(reinterpret_cast<std::uintptr_t>(&library));
  key += paced ? " paced" : " host";
  for (const Parameter& p : params) {
    key += '\n' + p.key + '=' + p.value;  // keys and values are single-line config scalars
  }
  return key;
}

}  // namespace

std::unique_ptr<CounterCard> open_driver_card(const std::string& path,
                                              const std::vector<Parameter>& parameters,
                                              const DriverCardOptions& options) {
  const bool paced_by_driver = options.paced_by_driver;
  const std::shared_ptr<const CardDriverLibrary> library = CardDriverLibrary::open(path);
  // Cards are shared by the axes that open the same driver with the same parameters.
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<CardSession>> sessions;
  const std::lock_guard<std::mutex> lock(mutex);
  const std::string key = session_key(*library, parameters, paced_by_driver);
  std::shared_ptr<CardSession> session = sessions[key].lock();
  if (!session) {
    const DriverAxisProperties first = library->describe(parameters, 0);
    if (paced_by_driver && (first.flags & EDGESTAMP_CARD_PACES) == 0) {
      throw Error("card.paced_by: driver, but card driver " + quoted(path) +
                  " does not pace its reads (no EDGESTAMP_CARD_PACES): use paced_by: host");
    }
    std::vector<DriverAxisProperties> axes{first};
    for (std::uint32_t a = 1; a < first.axis_count; ++a) {
      axes.push_back(library->describe(parameters, a));
    }
    const std::vector<edgestamp_param> params = c_params(parameters);
    std::array<char, 512> error{};
    edgestamp_card* handle =
        library->descriptor().open(params.data(), params.size(), error.data(), error.size());
    if (handle == nullptr) {
      error.back() = '\0';
      const std::string message = one_line(error.data());
      throw Error("card driver " + quoted(path) + ": " +
                  (message.empty() ? "open failed and gave no reason" : message));
    }
    const auto timeout_ns =
        paced_by_driver ? static_cast<std::uint64_t>(std::max(0.0, options.stall_timeout_s) * 1e9)
                        : 0;
    session = std::make_shared<CardSession>(path, library->descriptor(), handle, std::move(axes),
                                            timeout_ns, library);
    sessions[key] = session;
  }
  if (options.axis >= session->properties(0).axis_count) {
    library->describe(parameters, options.axis);  // names the axis and the range
  }
  return std::make_unique<DriverCard>(session, options.axis, nullptr, options.max_samples);
}

std::unique_ptr<CounterCard> as_driver_card(std::unique_ptr<CounterCard> card) {
  DriverAxisProperties properties;
  properties.card = card->properties();
  // A card that does not bound its batches (a replay delivering every event) is read with a
  // buffer of the largest batch it can deliver, which it reports in fifo_depth.
  if (properties.card.fifo_depth == 0) {
    throw Error("in-tree card without a fifo_depth: cannot be read as a driver");
  }
  properties.flags = properties.card.delivers_register_file ? EDGESTAMP_CARD_APPLIES_SKIP : 0;
  edgestamp_card* handle = in_tree_handle(*card);
  auto session =
      std::make_shared<CardSession>("in-tree", in_tree_descriptor(), handle,
                                    std::vector<DriverAxisProperties>{properties}, 0, nullptr);
  return std::make_unique<DriverCard>(std::move(session), 0, std::move(card), 0);
}

}  // namespace edgestamp
