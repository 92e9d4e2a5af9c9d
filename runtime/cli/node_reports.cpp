#include "node_reports.hpp"

#include <cstdio>
#include <string>

namespace edgestamp {

void report(const CardNodeStats& s, const CardNode& card) {
  std::fprintf(
      stderr,
      "card: %llu periods, %llu batches, %llu missed periods, %llu late periods, %llu events, "
      "%llu lost in the FIFO, %llu write failures, %llu stalled reads\n",
      static_cast<unsigned long long>(s.periods), static_cast<unsigned long long>(s.batches),
      static_cast<unsigned long long>(s.missed_periods),
      static_cast<unsigned long long>(s.late_periods), static_cast<unsigned long long>(s.events),
      static_cast<unsigned long long>(s.events_lost),
      static_cast<unsigned long long>(s.write_failures), static_cast<unsigned long long>(s.stalls));
  if (s.loans_refused > 0) {
    std::fprintf(stderr, "card: %llu writes copied: no free loan in the writer's pool\n",
                 static_cast<unsigned long long>(s.loans_refused));
  }
  for (const std::string& line : card.driver_statistics()) {
    std::fprintf(stderr, "card driver: %s\n", line.c_str());
  }
}

void report(const HostStats& s) {
  std::fprintf(
      stderr,
      "host: %llu batches, %llu estimates, %llu invalid, %llu missing, %llu duplicate, "
      "%llu out of order, %llu axis resets, %llu write failures; %llu deadlines missed, "
      "%llu axes stale (%llu STALE estimates), %llu card writers lost; %llu batches "
      "held STARTING, %llu calibration tables refused; %llu late, %llu axes published "
      "by two cards\n",
      static_cast<unsigned long long>(s.batches), static_cast<unsigned long long>(s.estimates),
      static_cast<unsigned long long>(s.invalid_batches),
      static_cast<unsigned long long>(s.missing_batches),
      static_cast<unsigned long long>(s.duplicates),
      static_cast<unsigned long long>(s.out_of_order),
      static_cast<unsigned long long>(s.axis_resets),
      static_cast<unsigned long long>(s.write_failures),
      static_cast<unsigned long long>(s.deadline_misses),
      static_cast<unsigned long long>(s.stale_axes),
      static_cast<unsigned long long>(s.stale_estimates),
      static_cast<unsigned long long>(s.writers_lost),
      static_cast<unsigned long long>(s.starting_batches),
      static_cast<unsigned long long>(s.state_refused), static_cast<unsigned long long>(s.late),
      static_cast<unsigned long long>(s.axes_with_two_cards));
  if (s.loans_refused > 0) {
    std::fprintf(stderr, "host: %llu estimates copied: no free loan in the writer's pool\n",
                 static_cast<unsigned long long>(s.loans_refused));
  }
}

}  // namespace edgestamp
