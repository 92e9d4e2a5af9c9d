#include "edgestamp/config/card_config.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "driver_card_config.hpp"
#include "edgestamp/core/card_driver.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/sim/replay_card.hpp"
#include "edgestamp/sim/simulated_card.hpp"

namespace edgestamp {

namespace {

// Library code reports bad values without knowing where they came from; this puts the
// config file and line in front: the line of the key the message is about when it names
// one ("card.rate_hz ...", or the path of a file given by a key, whose reader names its own
// line), else the line of the section. Errors that already carry a location pass unchanged.
template <typename Build>
auto with_location(const ConfigNode& node, Build build,
                   const std::vector<std::pair<std::string, std::string>>& files = {}) {
  try {
    return build();
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    const std::string what = e.what();
    for (const auto& [key, path] : files) {
      if (!path.empty() && what.starts_with(path) && node.has(key)) {
        const ConfigNode value = node.child(key);
        throw ConfigError(location(node.file(), value.line()) + value.path() + ": " + what);
      }
    }
    const std::string prefix = "card.";
    if (what.starts_with(prefix)) {
      const std::string key =
          what.substr(prefix.size(), what.find_first_of(" .:/=", prefix.size()) - prefix.size());
      if (node.has(key)) {
        throw ConfigError(location(node.file(), node.child(key).line()) + what);
      }
    }
    node.fail(what);
  }
}

unsigned register_bits(const ConfigNode& card, const std::string& key) {
  return static_cast<unsigned>(std::stoul(card.choice(key, "32", {"16", "32", "64"})));
}

}  // namespace

sim::EncoderErrors encoder_errors(const ConfigNode& card) {
  sim::EncoderErrors e;
  if (const auto errors = card.optional_child("errors")) {
    e.cycle_deg = errors->number("cycle_deg", e.cycle_deg);
    e.pulse_width_deg = errors->number("pulse_width_deg", e.pulse_width_deg);
    e.phase_deg = errors->number("phase_deg", e.phase_deg);
    e.slit_width_deg = errors->number("slit_width_deg", e.slit_width_deg);
    e.eccentricity_arcmin = errors->number("eccentricity_arcmin", e.eccentricity_arcmin);
    e.eccentricity2_arcmin = errors->number("eccentricity2_arcmin", e.eccentricity2_arcmin);
    e.seed = errors->unsigned_integer("seed", e.seed);
    errors->reject_unknown();
  }
  return e;
}

namespace {

std::unique_ptr<CounterCard> make_simulated(const ConfigNode& card) {
  SimulatedCardSettings s;
  s.lines = card.integer("lines", 100, 1, 10'000'000);
  s.clock_hz = card.positive_number("clock_hz", 20e6);
  s.rate_hz = card.positive_number("rate_hz", 1e3);
  s.duration_s = card.positive_number("duration_s", 10.0);
  s.widths.counter_bits = register_bits(card, "counter_bits");
  s.widths.timestamp_bits = register_bits(card, "timestamp_bits");
  s.counter_offset = card.unsigned_integer("counter_offset", 0);
  s.timestamp_offset = card.unsigned_integer("timestamp_offset", 0);
  s.fifo_depth = static_cast<std::size_t>(card.integer("fifo_depth", 64, 1, 1'000'000));
  if (const auto hardware = card.optional_child("hardware_skip")) {
    s.hardware_skip = static_cast<std::uint32_t>(hardware->integer("skip", 0, 0, 1'000'000));
    s.hardware_skip_registers = static_cast<std::uint32_t>(
        hardware->integer("registers", 5, 2, static_cast<std::int64_t>(kMaxFitEvents)));
    hardware->reject_unknown();
  }
  s.errors = encoder_errors(card);
  s.clock_jitter_ns = card.number("clock_jitter_ns", 0.0);
  auto profile = make_profile(card.child("profile"));
  card.reject_unknown();
  return with_location(card, [&] { return std::make_unique<SimulatedCard>(s, profile); });
}

std::unique_ptr<CounterCard> make_replay(const ConfigNode& card) {
  ReplaySettings s;
  s.events_path = card.path_value("events");
  s.truth_path = card.path_value("truth", "");
  s.clock_hz = card.positive_number("clock_hz");
  s.counter_bits = register_bits(card, "counter_bits");
  s.timestamp_bits = register_bits(card, "timestamp_bits");
  s.counts_per_rev = card.positive_number("counts_per_rev");
  s.rate_hz = card.positive_number("rate_hz");
  s.first_sample_ticks = card.unsigned_integer("first_sample_ticks", 0);
  s.initial_count = card.unsigned_integer("initial_count", 0);
  s.initial_position_rad = card.number("initial_position_rad", 0.0);
  s.samples = card.unsigned_integer("samples", 0);
  s.fifo_depth = static_cast<std::size_t>(card.integer("fifo_depth", 0, 0, 1'000'000));
  card.reject_unknown();
  return with_location(card, [&] { return std::make_unique<ReplayCard>(s); },
                       {{"events", s.events_path}, {"truth", s.truth_path}});
}

}  // namespace

std::shared_ptr<const sim::MotionProfile> make_profile(const ConfigNode& p) {
  const std::string type = p.choice(
      "type", "sine",
      {"sine", "constant_velocity", "constant_acceleration", "trapezoid", "vibration", "chirp"});
  // Unknown keys first: a misspelt key ("amplitud") is then reported as itself, with the
  // known ones, instead of as the correct key being missing.
  static const std::map<std::string, std::vector<std::string>> kKeys = {
      {"sine", {"amplitude_rad", "frequency_hz"}},
      {"constant_velocity", {"velocity_rad_s"}},
      {"constant_acceleration", {"acceleration_rad_s2", "initial_velocity_rad_s"}},
      {"trapezoid", {"distance_rad", "v_max_rad_s", "a_max_rad_s2", "dwell_s"}},
      {"vibration", {"amplitude_rad", "frequency_hz"}},
      {"chirp", {"amplitude_rad", "f0_hz", "f1_hz", "sweep_s"}}};
  p.mark_used("offset_rad");
  for (const std::string& key : kKeys.at(type)) p.mark_used(key);
  p.reject_unknown();
  std::shared_ptr<const sim::MotionProfile> profile;
  const double offset = p.number("offset_rad", 0.0);
  profile = with_location(p, [&]() -> std::shared_ptr<const sim::MotionProfile> {
    if (type == "sine") {
      return std::make_shared<sim::SineProfile>(p.number("amplitude_rad"),
                                                p.positive_number("frequency_hz"), offset);
    }
    if (type == "constant_velocity") {
      return std::make_shared<sim::ConstantVelocityProfile>(p.number("velocity_rad_s"), offset);
    }
    if (type == "constant_acceleration") {
      return std::make_shared<sim::ConstantAccelerationProfile>(
          p.number("acceleration_rad_s2"), p.number("initial_velocity_rad_s", 0.0), offset);
    }
    if (type == "trapezoid") {
      return std::make_shared<sim::TrapezoidalMoveProfile>(
          p.number("distance_rad"), p.number("v_max_rad_s"), p.number("a_max_rad_s2"),
          p.number("dwell_s", 0.0), offset);
    }
    if (type == "vibration") {
      return std::make_shared<sim::VibrationProfile>(p.number("amplitude_rad"),
                                                     p.positive_number("frequency_hz"), offset);
    }
    return std::make_shared<sim::ChirpProfile>(
        p.number("amplitude_rad"), p.positive_number("f0_hz"), p.positive_number("f1_hz"),
        p.positive_number("sweep_s"), offset);
  });
  return profile;
}

std::string card_type(const ConfigNode& card) {
  return card.choice("type", "simulated", {"simulated", "replay", "driver"});
}

CardProperties card_properties(const ConfigNode& card) {
  if (card_type(card) == "driver") return driver_card_properties(card);
  const bool simulated = card_type(card) == "simulated";
  CardProperties p;
  p.clock_hz =
      simulated ? card.positive_number("clock_hz", 20e6) : card.positive_number("clock_hz");
  p.rate_hz = simulated ? card.positive_number("rate_hz", 1e3) : card.positive_number("rate_hz");
  p.counts_per_rev = simulated
                         ? 4.0 * static_cast<double>(card.integer("lines", 100, 1, 10'000'000))
                         : card.positive_number("counts_per_rev");
  p.widths = {register_bits(card, "counter_bits"), register_bits(card, "timestamp_bits")};
  p.initial_position_rad = simulated ? 0.0 : card.number("initial_position_rad", 0.0);
  return p;
}

CardSize card_size(const ConfigNode& card) {
  CardSize size;
  char text[96];
  const std::string type = card_type(card);
  if (type == "driver") {
    if (card.has("duration_s")) {
      size.key = "duration_s";
      size.what = "duration_s " + card.text("duration_s") + " of a driver card";
      // The rate is the driver's; compare checks the samples it delivers as they come.
    }
  } else if (type == "simulated") {
    const double duration_s = card.positive_number("duration_s", 10.0);
    const double rate_hz = card.positive_number("rate_hz", 1e3);
    size.samples = std::floor(duration_s * rate_hz);
    size.key = "duration_s";
    std::snprintf(text, sizeof text, "%g s at %g Hz", duration_s, rate_hz);
    size.what = text;
    const auto lines = static_cast<std::uint64_t>(card.integer("lines", 100, 1, 10'000'000));
    size.edge_table_bytes = 4 * lines * sizeof(double);
  } else if (const std::uint64_t samples = card.unsigned_integer("samples", 0); samples > 0) {
    size.samples = static_cast<double>(samples);
    size.key = "samples";
    size.what = "samples " + std::to_string(samples);
  }
  return size;
}

std::unique_ptr<CounterCard> make_card(const ConfigNode& card) {
  const std::string type = card_type(card);
  if (type == "driver") return make_driver_card(card);
  // One path for every card: the in-tree ones are read through the driver ABI too.
  return as_driver_card(type == "simulated" ? make_simulated(card) : make_replay(card));
}

}  // namespace edgestamp
