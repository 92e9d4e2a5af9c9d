// Faults across processes: a card or a host killed with SIGKILL mid-run (no clean-up, as a
// crash or the OOM killer leaves it) and started again, with the other nodes still running.
// Runs serially (RUN_SERIAL): deadlines of 2 ms and leases of 0.5 s want the machine to
// themselves, and the time bounds are generous for a loaded CI machine all the same.
#include <gtest/gtest.h>
#include <unistd.h>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "child_process.hpp"
#include "dds_test_config.hpp"
#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/dds/estimate_monitor.hpp"
#include "edgestamp/estimator.hpp"
#include "polling.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

using test::wait_until;

namespace dds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using test::ChildProcess;

constexpr std::uint32_t kHostBits = 0xFFFF0000u;
constexpr std::size_t kKeys = 4;  // 2 axes x 2 estimators

// Two axes of naive and ts3 on a domain of the test's own; the topic prefix carries the pid
// as well, so that a developer's run on the same domain never mixes its samples into ours.
std::string config_text(const std::string& transport) {
  test::DdsTestConfig c;
  c.domain_id = test::unique_domain_id();
  c.transport = transport;
  c.axes = "2";
  c.estimators = {"naive", "ts3"};
  c.topic_prefix = "faults" + std::to_string(::getpid()) + "/";
  return test::dds_test_yaml(c);
}

struct Arrival {
  std::uint32_t axis;
  std::string estimator;
  std::uint64_t sequence;
  std::uint32_t status;
  double position;
  double velocity;
  Clock::time_point at;
};
using Key = std::pair<std::uint32_t, std::string>;

bool fresh(const Arrival& a) { return (a.status & status::kStale) == 0; }
double ms_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

// Every estimate a subscriber received, in arrival order, with the steady time of arrival.
class Arrivals {
 public:
  void add(const msg::Estimate& e) {
    const Arrival a{e.axis(),    e.estimator().data(), e.source_sequence_number(),
                    e.status(),  e.position(),         e.velocity(),
                    Clock::now()};
    std::lock_guard<std::mutex> lock(mutex_);
    all_.push_back(a);
  }
  std::vector<Arrival> since(Clock::time_point from) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Arrival> out;
    for (const Arrival& a : all_) {
      if (a.at >= from) out.push_back(a);
    }
    return out;
  }
  // Per (axis, estimator): how many estimates not flagged STALE arrived since `from`.
  std::map<Key, std::size_t> fresh_since(Clock::time_point from) const {
    std::map<Key, std::size_t> n;
    for (const Arrival& a : since(from)) {
      if (fresh(a)) ++n[{a.axis, a.estimator}];
    }
    return n;
  }
  // true once each of the kKeys (axis, estimator) pairs has `count` fresh estimates.
  bool all_fresh_since(Clock::time_point from, std::size_t count) const {
    const auto n = fresh_since(from);
    return n.size() == kKeys && std::all_of(n.begin(), n.end(), [&](const auto& entry) {
             return entry.second >= count;
           });
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Arrival> all_;
};

// A number from the host's stats line, e.g. "3 axis resets".
// (No std::regex: g++ 12 warns falsely inside it under ASan, and the builds use -Werror.)
long long stat(const std::string& report, const std::string& what) {
  for (std::size_t at = report.find(" " + what); at != std::string::npos;
       at = report.find(" " + what, at + 1)) {
    std::size_t begin = at;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(report[begin - 1])) != 0) --begin;
    if (begin < at) return std::stoll(report.substr(begin, at - begin));
  }
  return -1;
}

// Fast DDS's shared-memory files (segments, port queues, their lock files and semaphores).
std::set<std::string> shm_files() {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string name = entry.path().filename().string();
    if (name.find("fastrtps_") != std::string::npos) names.insert(name);
  }
  return names;
}

// The files of /dev/shm that a process has open or mapped (a live participant maps its
// segments and port queues and holds their `_el` lock files open).
std::set<std::string> shm_files_in_use() {
  std::set<std::string> used;
  std::error_code ec;
  const auto note = [&](const std::string& text) {
    const std::size_t at = text.find("/dev/shm/");
    if (at == std::string::npos) return;
    std::string name = text.substr(at + 9);
    const std::size_t end = name.find(' ');  // " (deleted)"
    used.insert(end == std::string::npos ? name : name.substr(0, end));
  };
  for (const auto& proc : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string pid = proc.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::error_code fd_ec;
    for (const auto& fd : std::filesystem::directory_iterator(proc.path() / "fd", fd_ec)) {
      std::error_code link_ec;
      note(std::filesystem::read_symlink(fd.path(), link_ec).string());
    }
    std::ifstream maps(proc.path() / "maps");
    for (std::string line; std::getline(maps, line);) note(line);
  }
  return used;
}

// Fast DDS 2.9 never removes what a killed process left in /dev/shm (the next participant
// reuses the port queues of the same names, but not the dead one's segments: ~0.5 MB each,
// for good). Removes those of `names` nobody has open, as `fastdds shm clean` would, so
// that repeated runs do not fill /dev/shm. Returns how many were removed.
std::size_t remove_unused(const std::set<std::string>& names) {
  const std::set<std::string> used = shm_files_in_use();
  std::size_t removed = 0;
  for (const std::string& name : names) {
    std::error_code ec;
    if (used.count(name) == 0 && std::filesystem::remove("/dev/shm/" + name, ec)) ++removed;
  }
  return removed;
}

// Removes the unused ones of `files` at scope exit, also when an assertion ends the test.
struct RemoveUnusedAtExit {
  const std::set<std::string>& files;
  ~RemoveUnusedAtExit() { remove_unused(files); }
};

// The shared-memory ports a process listens on: it holds their `_el` lock files open.
std::string listening_ports(pid_t pid) {
  std::string ports;
  std::error_code ec;
  const std::filesystem::path fds = "/proc/" + std::to_string(pid) + "/fd";
  for (const auto& fd : std::filesystem::directory_iterator(fds, ec)) {
    std::error_code link_ec;
    const std::string target = std::filesystem::read_symlink(fd.path(), link_ec).string();
    const std::size_t at = target.find("fastrtps_port");
    if (at != std::string::npos && target.size() > 3 &&
        target.compare(target.size() - 3, 3, "_el") == 0) {
      ports += " " + target.substr(at + 13, target.size() - 3 - at - 13);
    }
  }
  return ports;
}

std::size_t count_present(const std::set<std::string>& names) {
  const std::set<std::string> now = shm_files();
  return static_cast<std::size_t>(std::count_if(
      names.begin(), names.end(), [&](const std::string& n) { return now.count(n); }));
}

// A plain estimates reader with its own listener: EstimateMonitor does not report liveliness.
class EstimatesProbe final : public dds::DataReaderListener {
 public:
  struct Liveliness {
    dds::LivelinessChangedStatus status;
    Clock::time_point at;
  };

  void on_data_available(dds::DataReader* reader) override {
    msg::Estimate estimate;
    dds::SampleInfo info;
    while (reader->take_next_sample(&estimate, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) arrivals.add(estimate);
    }
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
    std::lock_guard<std::mutex> lock(mutex_);
    liveliness_.push_back({s, Clock::now()});
  }
  // The first change since `from` that `match` accepts, if any.
  bool find(Clock::time_point from,
            const std::function<bool(const dds::LivelinessChangedStatus&)>& match,
            Liveliness& found) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Liveliness& l : liveliness_) {
      if (l.at >= from && match(l.status)) {
        found = l;
        return true;
      }
    }
    return false;
  }

  Arrivals arrivals;

 private:
  mutable std::mutex mutex_;
  std::vector<Liveliness> liveliness_;
};

TEST(Faults, AKilledCardIsFlaggedStaleWithinAFewPeriodsAndItsRestartIsANewRun) {
  const test::TempDir dir;
  const std::string yaml = config_text("shm");
  const std::string config_path = dir.write("faults.yaml", yaml);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "faults.yaml"));
  const std::string cli = EDGESTAMP_CLI_PATH;
  const auto path = [&](const std::string& name) { return (dir.path() / name).string(); };

  Arrivals arrivals;
  DdsContext subscriber_dds(config.dds, "test_faults_subscriber", config.rate_hz);
  EstimateMonitor subscriber(subscriber_dds, false,
                             [&](const msg::Estimate& e) { arrivals.add(e); });
  ChildProcess host({cli, "host", config_path, "--seconds", "120"}, path("host.out"),
                    path("host.err"));
  ASSERT_TRUE(host.started());
  ASSERT_TRUE(subscriber.wait_for_writers(1, 20.0)) << host.err();

  const std::vector<std::string> card_args = {
      cli, "card", config_path, "--seconds", "120", "--wait-for-readers", "1"};
  const std::set<std::string> files_before = shm_files();
  const auto started = Clock::now();
  auto card = std::make_unique<ChildProcess>(card_args, path("card.out"), path("card.err"));
  ASSERT_TRUE(card->started());
  ASSERT_TRUE(wait_until(30.0, [&] { return arrivals.all_fresh_since(started, 500); }))
      << card->err();
  std::set<std::string> card_files;
  for (const std::string& name : shm_files()) {
    if (files_before.count(name) == 0) card_files.insert(name);
  }
  const RemoveUnusedAtExit remove_at_exit{card_files};

  // The kill: the card's last batch is at most a period old.
  const auto killed = Clock::now();
  card->signal(SIGKILL);
  EXPECT_EQ(card->wait(), 128 + SIGKILL);
  // Long enough for the card's writer to lose its liveliness lease (0.5 s) at the host too.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_TRUE(host.running()) << host.err();

  const auto restarted = Clock::now();
  card = std::make_unique<ChildProcess>(card_args, path("card2.out"), path("card2.err"));
  ASSERT_TRUE(card->started());
  ASSERT_TRUE(wait_until(30.0, [&] { return arrivals.all_fresh_since(restarted, 500); }))
      << card->err();
  ASSERT_TRUE(host.running()) << host.err();

  // The silence, per (axis, estimator): the last estimates before the kill, then exactly one
  // STALE copy of the last one, within a few periods (2 ms deadline) of the kill. On a loaded
  // machine that copy may come just before the kill (a batch late by more than 2 ms), or a
  // late batch may interrupt it; what counts is what follows the last fresh estimate.
  std::map<Key, std::vector<Arrival>> before, after;
  for (const Arrival& a : arrivals.since(started)) {
    (a.at < restarted ? before : after)[{a.axis, a.estimator}].push_back(a);
  }
  ASSERT_EQ(before.size(), kKeys);
  ASSERT_EQ(after.size(), kKeys);
  double worst_stale_ms = 0.0;
  for (const auto& [key, list] : before) {
    SCOPED_TRACE("axis " + std::to_string(key.first) + " " + key.second);
    const auto last_fresh = std::find_if(list.rbegin(), list.rend(), fresh);
    ASSERT_NE(last_fresh, list.rend());
    std::string tail;  // what the subscriber saw last, for the failure message
    for (std::size_t k = list.size() > 4 ? list.size() - 4 : 0; k < list.size(); ++k) {
      tail += " seq " + std::to_string(list[k].sequence) + " " + status::describe(list[k].status) +
              " at " + std::to_string(ms_between(killed, list[k].at)) + " ms;";
    }
    ASSERT_EQ(last_fresh - list.rbegin(), 1)
        << "one STALE estimate per silence, after the last fresh one; the last arrivals:" << tail;
    const Arrival& stale = list.back();
    const Arrival& last = *last_fresh;
    EXPECT_LT(ms_between(last.at, killed), 100.0) << "the card ran until the kill";
    EXPECT_FALSE(fresh(stale)) << status::describe(stale.status);
    EXPECT_EQ(stale.status & status::kValid, 0u) << status::describe(stale.status);
    EXPECT_EQ(stale.sequence, last.sequence);  // the last sample it stands for, held
    EXPECT_EQ(stale.velocity, last.velocity);
    EXPECT_EQ(stale.position, last.position);
    const double stale_ms = ms_between(killed, stale.at);
    worst_stale_ms = std::max(worst_stale_ms, stale_ms);
    EXPECT_LT(stale_ms, 200.0);
  }

  // The restart: a new run from sequence 0, flagged AXIS_RESET once, then plain VALID.
  std::uint64_t first_valid = 0;
  std::uint64_t lost_in_new_run = 0;
  for (const auto& [key, list] : after) {
    SCOPED_TRACE("axis " + std::to_string(key.first) + " " + key.second);
    const Arrival& first = list.front();
    EXPECT_TRUE(fresh(first));
    EXPECT_EQ(first.sequence, 0u);
    EXPECT_NE(first.status & status::kAxisReset, 0u) << status::describe(first.status);
    const auto valid = std::find_if(list.begin() + 1, list.end(), [](const Arrival& a) {
      return (a.status & status::kValid) != 0 && (a.status & kHostBits) == 0;
    });
    ASSERT_NE(valid, list.end());
    // VALID without a host bit (the plugin's own WARMING_UP may still be set): from the
    // second sample of the new run on, as the deterministic simulated card gives it.
    EXPECT_LT(valid->sequence, 50u) << "back to plain VALID within 50 samples";
    first_valid = std::max(first_valid, valid->sequence);
    // AXIS_RESET once, for the new run; again only with SEQUENCE_GAP, where a loaded machine
    // lost batches (a STALE copy of an estimate repeats its bits: not counted).
    for (auto a = list.begin() + 1; a != list.end(); ++a) {
      if (fresh(*a) && (a->status & status::kAxisReset) != 0) {
        EXPECT_NE(a->status & status::kSequenceGap, 0u) << status::describe(a->status);
      }
    }
    // Nothing repeated in the new run; anything lost is counted (0 on an idle machine).
    std::uint64_t previous = 0;
    for (const Arrival& a : list) {
      if (!fresh(a) || a.sequence == 0) continue;
      ASSERT_GT(a.sequence, previous);
      lost_in_new_run += a.sequence - previous - 1;
      previous = a.sequence;
    }
  }

  card->signal(SIGINT);
  EXPECT_EQ(card->wait(), 0) << card->err();
  host.signal(SIGINT);
  EXPECT_EQ(host.wait(), 0) << host.err();
  const std::string report = host.err();
  EXPECT_GE(stat(report, "axis resets"), 2) << report;
  EXPECT_GE(stat(report, "axes stale"), 2) << report;
  EXPECT_GE(stat(report, "card writers lost"), 1) << report;
  EXPECT_EQ(stat(report, "invalid"), 0) << report;
  const std::size_t left_by_kill = count_present(card_files);
  std::cout << "[ measured ] STALE at most " << worst_stale_ms << " ms after the kill; "
            << left_by_kill << " of the killed card's " << card_files.size()
            << " shared-memory files left at the end; plain VALID again from sequence "
            << first_valid << " of the new run, " << lost_in_new_run
            << " estimates of it lost; host: " << report;
}

// Kills the host while the card runs, restarts it after `restart_after_s`, and expects a
// subscriber to see the killed host's estimates writer not alive (its liveliness lease
// expired) within `lost_within_s` of the kill, and the restarted host to deliver. Over shm
// the restart first removes what the killed host left in /dev/shm: without that, 3 of 10
// restarted hosts were never discovered (docs/reliability.md).
void kill_and_restart_the_host(const std::string& transport, double restart_after_s,
                               double lost_within_s) {
  const test::TempDir dir;
  const std::string yaml = config_text(transport);
  const std::string config_path = dir.write("faults.yaml", yaml);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "faults.yaml"));
  const std::string cli = EDGESTAMP_CLI_PATH;
  const auto path = [&](const std::string& name) { return (dir.path() / name).string(); };

  // Declared before the participant: the listener outlives the reader it listens to.
  EstimatesProbe probe;
  DdsContext subscriber_dds(config.dds, "test_faults_subscriber", config.rate_hz);
  dds::DataReader* reader = subscriber_dds.create_reader(TopicKind::kEstimates, &probe);
  const auto matched_writers = [&] {
    dds::SubscriptionMatchedStatus s;
    reader->get_subscription_matched_status(s);
    return s.current_count;
  };

  const std::vector<std::string> host_args = {cli, "host", config_path, "--seconds", "120"};
  const std::set<std::string> files_before = shm_files();
  auto host = std::make_unique<ChildProcess>(host_args, path("host.out"), path("host.err"));
  ASSERT_TRUE(host->started());
  ASSERT_TRUE(wait_until(20.0, [&] { return matched_writers() >= 1; })) << host->err();
  // What the host created: its own segments and port queues (before the card's appear).
  std::set<std::string> host_files;
  for (const std::string& name : shm_files()) {
    if (files_before.count(name) == 0) host_files.insert(name);
  }
  const RemoveUnusedAtExit remove_at_exit{host_files};
  ChildProcess card({cli, "card", config_path, "--seconds", "120", "--wait-for-readers", "1"},
                    path("card.out"), path("card.err"));
  ASSERT_TRUE(card.started());
  const auto started = Clock::now();
  ASSERT_TRUE(wait_until(30.0, [&] { return probe.arrivals.all_fresh_since(started, 500); }))
      << card.err();
  const std::string killed_ports = listening_ports(host->pid());
  const auto killed = Clock::now();
  host->signal(SIGKILL);
  EXPECT_EQ(host->wait(), 128 + SIGKILL);
  const std::size_t left_by_kill = count_present(host_files);
  const auto gone = [](const dds::LivelinessChangedStatus& s) {
    return s.not_alive_count_change > 0 || s.alive_count_change < 0;
  };
  EstimatesProbe::Liveliness lost;
  wait_until(restart_after_s, [&] { return probe.find(killed, gone, lost); });
  ASSERT_TRUE(card.running()) << "the card must not notice: " << card.err();

  // The restart maps new segments next to the dead ones; it must match and deliver.
  const auto restarted = Clock::now();
  host = std::make_unique<ChildProcess>(host_args, path("host2.out"), path("host2.err"));
  ASSERT_TRUE(host->started());
  if (!wait_until(30.0, [&] { return probe.arrivals.all_fresh_since(restarted, 500); })) {
    std::string counts;
    for (const auto& [key, n] : probe.arrivals.fresh_since(restarted)) {
      counts += " axis " + std::to_string(key.first) + " " + key.second + ": " + std::to_string(n);
    }
    const int matched = matched_writers();
    counts += "; the killed host listened on shared-memory ports" + killed_ports +
              ", the new host listens on" + listening_ports(host->pid());
    host->signal(SIGINT);
    host->wait();
    FAIL() << "the restarted host delivered too little in 30 s:" << counts << "; " << matched
           << " writers matched; new host: " << host->err();
  }
  const std::string new_ports = listening_ports(host->pid());
  const double first_ms = ms_between(restarted, probe.arrivals.since(restarted).front().at);
  EstimatesProbe::Liveliness alive;
  EXPECT_TRUE(probe.find(
      restarted, [](const dds::LivelinessChangedStatus& s) { return s.alive_count_change > 0; },
      alive));
  // The new host's estimates per (axis, estimator): the card's sequence numbers go on
  // (a new host starts every axis afresh, no reset), and turn VALID.
  std::map<Key, std::vector<Arrival>> after;
  std::size_t gaps_after_restart = 0;
  for (const Arrival& a : probe.arrivals.since(restarted)) {
    if (fresh(a)) after[{a.axis, a.estimator}].push_back(a);
  }
  ASSERT_EQ(after.size(), kKeys);
  for (const auto& [key, list] : after) {
    SCOPED_TRACE("axis " + std::to_string(key.first) + " " + key.second);
    for (std::size_t k = 1; k < list.size(); ++k) {
      ASSERT_GT(list[k].sequence, list[k - 1].sequence);  // nothing repeated or reordered
      // A new host on a loaded machine may miss batches while it starts (keep-last 16): then
      // the next estimate says so. Nothing is lost silently.
      if (list[k].sequence != list[k - 1].sequence + 1) {
        ++gaps_after_restart;
        EXPECT_NE(list[k].status & status::kSequenceGap, 0u)
            << "sequence " << list[k - 1].sequence << " -> " << list[k].sequence
            << " without SEQUENCE_GAP: " << status::describe(list[k].status);
      }
    }
    // VALID again, or LATE (which clears VALID): a sanitizer-slowed host on a busy machine
    // processed the last batch more than two periods after it was sent (seen in CI), which is
    // the machine's delay, not the restart's.
    const std::uint32_t last = list.back().status;
    EXPECT_TRUE((last & status::kValid) != 0 || (last & status::kLate) != 0)
        << status::describe(last);
  }
  const std::size_t left_after_restart = count_present(host_files);

  const bool seen =
      wait_until(std::max(0.0, lost_within_s - ms_between(killed, Clock::now()) / 1e3),
                 [&] { return probe.find(killed, gone, lost); });
  ASSERT_TRUE(seen) << "the killed host's writer still counts as alive " << lost_within_s
                    << " s after the kill";
  const double lost_ms = ms_between(killed, lost.at);
  EXPECT_GT(lost.status.not_alive_count_change, 0) << "removed, not seen dead";
  // The new host's writer is the one alive; the dead one is no longer counted alive.
  EXPECT_EQ(lost.status.alive_count, lost.at > restarted ? 1 : 0);

  host->signal(SIGINT);
  EXPECT_EQ(host->wait(), 0) << host->err();
  card.signal(SIGINT);
  EXPECT_EQ(card.wait(), 0) << card.err();
  EXPECT_GT(stat(host->err(), "estimates"), 0) << host->err();
  const std::size_t left_at_exit = count_present(host_files);
  std::cout << "[ measured ] the killed host's writer "
            << (lost.status.not_alive_count_change > 0 ? "not alive " : "removed ") << lost_ms
            << " ms after the kill; the new host's first estimate " << first_ms
            << " ms after its start (" << gaps_after_restart
            << " flagged gaps after it); shared-memory files of the killed host: "
            << host_files.size() << ", left by the kill " << left_by_kill << " (ports"
            << killed_ports << "; the new host's:" << new_ports
            << "), still there with the new host " << left_after_restart
            << ", after the new host's exit " << left_at_exit << "\n";
}

// What the configuration promises (dds.estimates.lease_s 0.5 s: a dead node is told from a
// slow one within the lease) while the card runs on. With AUTOMATIC liveliness Fast DDS 2.9
// kept the killed host's writer alive for its 20 s participant lease: any other participant's
// automatic assertions renewed it (eProsima/Fast-DDS#4373). Writers are MANUAL_BY_TOPIC now.
TEST(Faults, AKilledHostIsNotAliveAtSubscribersWithinItsLeaseAndItsRestartDeliversOverUdp) {
  kill_and_restart_the_host("udp", 2.0, 2.0);
}

TEST(Faults, AKilledHostIsNotAliveAtSubscribersWithinItsLeaseAndItsRestartDeliversOverShm) {
  kill_and_restart_the_host("shm", 2.0, 2.0);
}

// The other side of MANUAL_BY_TOPIC: a host with nothing to write (no card) must not look
// dead. It asserts its liveliness every lease / 3 while idle.
TEST(Faults, AnIdleHostStaysAliveAtSubscribers) {
  const test::TempDir dir;
  const std::string yaml = config_text("udp");
  const std::string config_path = dir.write("faults.yaml", yaml);
  const RuntimeConfig config = load_runtime_config(ConfigNode::from_string(yaml, "faults.yaml"));
  EstimatesProbe probe;
  DdsContext subscriber_dds(config.dds, "test_faults_subscriber", config.rate_hz);
  dds::DataReader* reader = subscriber_dds.create_reader(TopicKind::kEstimates, &probe);
  ChildProcess host({EDGESTAMP_CLI_PATH, "host", config_path, "--seconds", "60"},
                    (dir.path() / "host.out").string(), (dir.path() / "host.err").string());
  ASSERT_TRUE(host.started());
  const auto alive = [](const dds::LivelinessChangedStatus& s) { return s.alive_count > 0; };
  EstimatesProbe::Liveliness first;
  ASSERT_TRUE(wait_until(20.0, [&] { return probe.find(Clock::time_point{}, alive, first); }))
      << host.err();
  // Eight leases without a single estimate written.
  const double idle_s = 8 * config.dds.estimates.lease_s;
  std::this_thread::sleep_for(std::chrono::duration<double>(idle_s));
  EstimatesProbe::Liveliness lost;
  EXPECT_FALSE(probe.find(
      first.at, [](const dds::LivelinessChangedStatus& s) { return s.not_alive_count > 0; }, lost))
      << "the idle host was seen not alive " << ms_between(first.at, lost.at)
      << " ms after it was first seen alive";
  dds::LivelinessChangedStatus now;
  reader->get_liveliness_changed_status(now);
  EXPECT_EQ(now.alive_count, 1);
  EXPECT_TRUE(probe.arrivals.since(first.at).empty());  // it really wrote nothing
  host.signal(SIGINT);
  EXPECT_EQ(host.wait(), 0) << host.err();
}

}  // namespace
}  // namespace edgestamp
