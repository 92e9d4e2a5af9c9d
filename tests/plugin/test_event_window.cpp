// Eq. (5) selection and the two cases of the set K (§4.2), against hand-worked sequences.
#include <gtest/gtest.h>

#include <vector>

#include "edgestamp/internal/skip_event_window.hpp"

namespace edgestamp {
namespace {

// Pushes events k = 1..last (ticks = k) and returns K, newest first, as event numbers.
std::vector<std::int64_t> window_after(std::uint32_t n, std::uint32_t skip, std::int64_t last) {
  SkipEventWindow window;
  window.configure(n, skip);
  for (std::int64_t k = 1; k <= last; ++k) window.push({k, k});
  std::vector<std::int64_t> k_set;
  for (std::uint32_t i = 0; i < window.size(); ++i) k_set.push_back(window[i].ticks);
  return k_set;
}

using K = std::vector<std::int64_t>;

TEST(SkipEventWindow, EmptyUntilTheFirstEvent) {
  SkipEventWindow window;
  window.configure(5, 3);
  EXPECT_EQ(window.size(), 0u);
  EXPECT_TRUE(window.empty());
}

TEST(SkipEventWindow, SkipZeroKeepsTheLastNEvents) {
  EXPECT_EQ(window_after(3, 0, 1), (K{1}));
  EXPECT_EQ(window_after(3, 0, 2), (K{2, 1}));
  EXPECT_EQ(window_after(3, 0, 3), (K{3, 2, 1}));
  EXPECT_EQ(window_after(3, 0, 7), (K{7, 6, 5}));
}

TEST(SkipEventWindow, SkipOneStoresOddEventsAndAlwaysTheLatest) {
  // k_sigma = 1, 3, 5, 7, ...
  EXPECT_EQ(window_after(3, 1, 1), (K{1}));     // k = k_sigma(N): case 2
  EXPECT_EQ(window_after(3, 1, 2), (K{2, 1}));  // case 1: latest plus stored
  EXPECT_EQ(window_after(3, 1, 3), (K{3, 1}));
  EXPECT_EQ(window_after(3, 1, 4), (K{4, 3, 1}));
  EXPECT_EQ(window_after(3, 1, 5), (K{5, 3, 1}));
  EXPECT_EQ(window_after(3, 1, 6), (K{6, 5, 3}));  // case 1: n-1 stored events
  EXPECT_EQ(window_after(3, 1, 7), (K{7, 5, 3}));  // case 2: n stored events
}

TEST(SkipEventWindow, SkipThreeStoresEveryFourthEvent) {
  // k_sigma = 1, 5, 9, 13, ...
  EXPECT_EQ(window_after(3, 3, 4), (K{4, 1}));
  EXPECT_EQ(window_after(3, 3, 5), (K{5, 1}));
  EXPECT_EQ(window_after(3, 3, 8), (K{8, 5, 1}));
  EXPECT_EQ(window_after(3, 3, 9), (K{9, 5, 1}));
  EXPECT_EQ(window_after(3, 3, 12), (K{12, 9, 5}));
  EXPECT_EQ(window_after(3, 3, 13), (K{13, 9, 5}));
  EXPECT_EQ(window_after(5, 3, 23), (K{23, 21, 17, 13, 9}));
}

TEST(SkipEventWindow, CountingContinuesAcrossPushesInAnyGrouping) {
  // The selection depends on the event number since start only, not on sample boundaries.
  SkipEventWindow a;
  a.configure(4, 2);
  for (std::int64_t k = 1; k <= 20; ++k) a.push({k, k});
  SkipEventWindow b;
  b.configure(4, 2);
  b.push({1, 1});
  for (std::int64_t k = 2; k <= 20; ++k) b.push({k, k});
  ASSERT_EQ(a.size(), b.size());
  for (std::uint32_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].ticks, b[i].ticks);
  EXPECT_EQ(a.events_seen(), 20u);
}

TEST(SkipEventWindow, LostEventsKeepTheSelectionPhase) {
  // Events 2..4 dropped by the card: event 5 is still k_sigma for sigma = 3.
  SkipEventWindow window;
  window.configure(3, 3);
  window.push({1, 1});
  window.count_lost(3);
  window.push({5, 5});
  window.push({6, 6});
  EXPECT_EQ(window.size(), 3u);
  EXPECT_EQ(window[0].ticks, 6);
  EXPECT_EQ(window[1].ticks, 5);
  EXPECT_EQ(window[2].ticks, 1);
}

TEST(SkipEventWindow, ResetStartsCountingAgain) {
  SkipEventWindow window;
  window.configure(3, 1);
  window.push({1, 1});
  window.push({2, 2});
  window.reset();
  window.push({10, 10});  // k = 1 again: stored
  window.push({11, 11});  // k = 2: not stored
  EXPECT_EQ(window.size(), 2u);
  EXPECT_EQ(window[0].ticks, 11);
  EXPECT_EQ(window[1].ticks, 10);
}

}  // namespace
}  // namespace edgestamp
