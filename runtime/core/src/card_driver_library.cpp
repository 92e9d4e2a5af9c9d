// Loading a card driver and checking what it describes, before anything reads a sample.
#include <dlfcn.h>
#include <sys/stat.h>

#include <array>
#include <cmath>
#include <mutex>

#include "edgestamp/core/card_driver.hpp"
#include "edgestamp/core/error.hpp"
#include "shared_library.hpp"

namespace edgestamp {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error("card driver " + quoted(path) + ": " + what);
}

const edgestamp_card_descriptor* call_entry_point(const std::string& path, void* handle) {
  ::dlerror();
  void* symbol = ::dlsym(handle, EDGESTAMP_CARD_ENTRY_POINT);
  if (symbol == nullptr) {
    // The likeliest mix-up: an estimator plugin given as card.driver.
    if (::dlsym(handle, EDGESTAMP_PLUGIN_ENTRY_POINT) != nullptr) {
      fail(path, "is an estimator plugin (" + quoted(EDGESTAMP_PLUGIN_ENTRY_POINT) +
                     "), not a card driver; give it as an estimator's plugin");
    }
    fail(path,
         "no symbol " + quoted(EDGESTAMP_CARD_ENTRY_POINT) + ": not an edgestamp card driver");
  }
  // POSIX guarantees that a dlsym result converts to the function pointer it names.
  const auto entry = reinterpret_cast<edgestamp_card_entry_fn>(symbol);
  const edgestamp_card_descriptor* descriptor = entry();
  if (descriptor == nullptr) {
    fail(path, quoted(EDGESTAMP_CARD_ENTRY_POINT) + " returned no descriptor");
  }
  return descriptor;
}

void check_size(const std::string& path, const char* name, std::uint32_t driver_size,
                std::size_t host_size) {
  if (driver_size == host_size) return;
  fail(path, std::string("struct ") + name + " is " + std::to_string(driver_size) +
                 " bytes in the driver but " + std::to_string(host_size) +
                 " bytes in this host (built against another card_abi.h)");
}

// Only abi_version may be read before it matches: another ABI's descriptor may be shorter.
void validate(const std::string& path, const edgestamp_card_descriptor& d) {
  if (d.abi_version != EDGESTAMP_CARD_ABI_VERSION) {
    fail(path, "was built for edgestamp card ABI " + std::to_string(d.abi_version) +
                   ", this host speaks card ABI " + std::to_string(EDGESTAMP_CARD_ABI_VERSION) +
                   ": rebuild it against this card_abi.h");
  }
  check_size(path, "edgestamp_card_descriptor", d.descriptor_size,
             sizeof(edgestamp_card_descriptor));
  check_size(path, "edgestamp_card_properties", d.properties_size,
             sizeof(edgestamp_card_properties));
  check_size(path, "edgestamp_card_sample", d.sample_size, sizeof(edgestamp_card_sample));
  check_size(path, "edgestamp_card_event", d.event_size, sizeof(edgestamp_card_event));
  check_size(path, "edgestamp_param", d.param_size, sizeof(edgestamp_param));
  const auto require = [&](bool present, const char* field) {
    if (!present) fail(path, std::string("descriptor has no ") + field);
  };
  require(d.driver_name != nullptr, "driver_name");
  require(d.driver_version != nullptr, "driver_version");
  require(d.parameters != nullptr, "parameters text");
  require(d.describe != nullptr, "describe function");
  require(d.open != nullptr, "open function");
  require(d.close != nullptr, "close function");
  require(d.read != nullptr, "read function");
}

bool positive_finite(double value) { return std::isfinite(value) && value > 0; }

bool register_width(std::uint32_t bits) { return bits == 16 || bits == 32 || bits == 64; }

constexpr std::uint32_t kKnownCardFlags =
    EDGESTAMP_CARD_APPLIES_SKIP | EDGESTAMP_CARD_PACES | EDGESTAMP_CARD_HAS_TRUTH;

}  // namespace

std::shared_ptr<const CardDriverLibrary> CardDriverLibrary::open(const std::string& path) {
  struct Entry {
    dev_t device;
    ino_t inode;
    std::weak_ptr<const CardDriverLibrary> library;
  };
  static std::mutex mutex;
  static std::vector<Entry> opened;
  DlHandle handle = open_shared_library("card driver", path);
  struct stat info {};
  const bool identified = ::stat(path.c_str(), &info) == 0;
  const std::lock_guard<std::mutex> lock(mutex);
  std::erase_if(opened, [](const Entry& e) { return e.library.expired(); });
  for (const Entry& e : opened) {
    if (!identified || e.device != info.st_dev || e.inode != info.st_ino) continue;
    if (auto library = e.library.lock()) return library;  // `handle` only adds a reference
  }
  const edgestamp_card_descriptor* descriptor = call_entry_point(path, handle.get());
  validate(path, *descriptor);
  std::shared_ptr<const CardDriverLibrary> library{
      new CardDriverLibrary(path, handle.get(), descriptor)};
  handle.release();
  if (identified) opened.push_back({info.st_dev, info.st_ino, library});
  return library;
}

CardDriverLibrary::CardDriverLibrary(std::string path, void* handle,
                                     const edgestamp_card_descriptor* descriptor)
    : path_(std::move(path)), handle_(handle), descriptor_(descriptor) {}

CardDriverLibrary::~CardDriverLibrary() { ::dlclose(handle_); }

DriverAxisProperties CardDriverLibrary::describe(const std::vector<Parameter>& parameters,
                                                 std::uint32_t axis) const {
  std::vector<edgestamp_param> params;
  params.reserve(parameters.size());
  for (const Parameter& p : parameters) params.push_back({p.key.c_str(), p.value.c_str()});
  edgestamp_card_properties p{};
  std::array<char, 512> error{};
  if (descriptor_->describe(params.data(), params.size(), axis, &p, error.data(), error.size()) !=
      0) {
    error.back() = '\0';
    const std::string message = one_line(error.data());
    fail(path_, message.empty() ? "refused its parameters and gave no reason" : message);
  }
  const auto broken = [&](const std::string& what) {
    fail(path_, "describe() reports " + what + " (card_abi.h)");
  };
  if (p.axis_count == 0 || p.axis_count > kMaxDriverAxes) {
    broken("axis_count " + std::to_string(p.axis_count) + ": must be 1.." +
           std::to_string(kMaxDriverAxes));
  }
  if (axis >= p.axis_count) {
    fail(path_, "card.axis " + std::to_string(axis) + ": the card has " +
                    std::to_string(p.axis_count) + (p.axis_count == 1 ? " axis" : " axes") +
                    " (0.." + std::to_string(p.axis_count - 1) + ")");
  }
  if (!register_width(p.counter_bits)) {
    broken("counter_bits " + std::to_string(p.counter_bits) + ": must be 16, 32 or 64");
  }
  if (!register_width(p.timestamp_bits)) {
    broken("timestamp_bits " + std::to_string(p.timestamp_bits) + ": must be 16, 32 or 64");
  }
  if (p.fifo_depth == 0 || p.fifo_depth > kMaxDriverFifoDepth) {
    broken("fifo_depth " + std::to_string(p.fifo_depth) + ": must be 1.." +
           std::to_string(kMaxDriverFifoDepth));
  }
  if ((p.flags & ~kKnownCardFlags) != 0 || p.reserved != 0) {
    broken("unknown flags " + std::to_string(p.flags & ~kKnownCardFlags));
  }
  if (!positive_finite(p.clock_hz)) broken("clock_hz " + std::to_string(p.clock_hz));
  if (!positive_finite(p.rate_hz)) broken("rate_hz " + std::to_string(p.rate_hz));
  if (!positive_finite(p.counts_per_rev)) {
    broken("counts_per_rev " + std::to_string(p.counts_per_rev));
  }
  if (!std::isfinite(p.initial_position_rad)) broken("a non-finite initial_position_rad");

  DriverAxisProperties out;
  out.axis_count = p.axis_count;
  out.flags = p.flags;
  out.card.clock_hz = p.clock_hz;
  out.card.rate_hz = p.rate_hz;
  out.card.counts_per_rev = p.counts_per_rev;
  out.card.widths = {p.counter_bits, p.timestamp_bits};
  out.card.initial_position_rad = p.initial_position_rad;
  out.card.fifo_depth = p.fifo_depth;
  out.card.delivers_register_file = (p.flags & EDGESTAMP_CARD_APPLIES_SKIP) != 0;
  return out;
}

}  // namespace edgestamp
