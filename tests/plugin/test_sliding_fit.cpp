// The sliding normal equations of issue 18 (sliding_fit.hpp, fit_window.hpp) against a
// from-scratch fit (polynomial_fit.hpp) on long streams: reversals, speed changes and stalls,
// skip changes, resets, lost events, counts near 2^40 and times near 2^52 ticks, and 10^6
// slides. Agreement within 1e-12 relative to the window's own scale: position and the
// derivatives in the window's centred time u (d/du, d^2/du^2) within 1e-12 of the largest
// |x| in the window (at least one count).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "edgestamp/internal/skip_event_window.hpp"
#include "fit_window.hpp"
#include "polynomial_fit.hpp"
#include "sliding_fit.hpp"

namespace edgestamp {
namespace {

constexpr double kClockHz = 20e6;
constexpr double kTolerance = 1e-12;

std::string as_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

// An encoder stream: edge crossings of x(t) = a sin(w t) + v t, with a drifting rate and,
// now and then, a stall (no edge for a while) and a burst; times strictly increase.
class Stream {
 public:
  Stream(std::uint32_t seed, std::int64_t first_ticks, std::int64_t first_edge)
      : random_(seed), ticks_(first_ticks), edge_(first_edge) {}

  EdgeEvent next() {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double roll = unit(random_);
    if (roll < 0.15) direction_ = -direction_;  // a reversal: the same edge back
    std::int64_t gap = 200 + static_cast<std::int64_t>(unit(random_) * 20000.0);
    if (roll > 0.995) gap *= 500;                            // a stall
    if (roll > 0.98 && roll <= 0.995) gap = 1 + gap / 1000;  // a burst
    ticks_ += gap;
    if (!(roll < 0.15)) edge_ += direction_;
    return {ticks_, edge_};
  }

 private:
  std::mt19937 random_;
  std::int64_t ticks_;
  std::int64_t edge_;
  std::int64_t direction_ = 1;
};

// The polynomial of polynomial_fit.hpp through K, as time stamping fitted it before issue 18.
struct Reference {
  bool ok = false;
  FittedPolynomial polynomial;
  double scale_counts = 1.0;  // the largest |x| in the window, at least one count
};

template <typename EventSet>
Reference reference_fit(const EventSet& k, std::uint32_t n, std::uint32_t order) {
  std::array<double, kMaxFitEvents> tau_s{};
  std::array<double, kMaxFitEvents> x{};
  Reference out;
  for (std::uint32_t i = 0; i < n; ++i) {
    tau_s[i] = static_cast<double>(wrapping_sub(k[i].ticks, k[0].ticks)) / kClockHz;
    x[i] = static_cast<double>(wrapping_sub(k[i].edge, k[0].edge));
    out.scale_counts = std::max(out.scale_counts, std::fabs(x[i]));
  }
  out.ok = fit_polynomial(order, tau_s.data(), x.data(), n, out.polynomial);
  return out;
}

// Differences in units of the window's scale, at dt ticks after K's newest event.
struct Difference {
  double position;
  double slope;      // d/du
  double curvature;  // d^2/du^2
  double worst() const { return std::max({position, slope, curvature}); }
};

Difference difference(const Reference& ref, const TickPolynomial& fit, double dt_ticks) {
  const PolynomialAtZero want = evaluate(ref.polynomial, dt_ticks / kClockHz);
  const PolynomialAtZero got = fit.at(dt_ticks);
  const double h = ref.polynomial.half_span_s;
  return {std::fabs(got.position - want.position) / ref.scale_counts,
          std::fabs(got.velocity - want.velocity) * h / ref.scale_counts,
          std::fabs(got.acceleration - want.acceleration) * h * h / ref.scale_counts};
}

// What TimeStampingEstimator::refit does with window_: slide along the journal, or rebuild;
// the frame drifted: rebuild and solve again. kUseReference: the estimator fits the window
// with polynomial_fit.hpp itself (the reference here), counted in `referred`.
struct Follower {
  SlidingFit sums;
  bool follows = false;
  std::uint64_t slid = 0;
  std::uint64_t rebuilt = 0;

  SlidingFit::Solved fit(FitWindow& window, std::uint32_t order, TickPolynomial& out) {
    const std::uint32_t n = window.size();
    const bool slid_now = follows && sums.follow(window, n);
    follows = true;
    if (slid_now) {
      ++slid;
    } else {
      ++rebuilt;
      if (!sums.rebuild(window, n)) return SlidingFit::Solved::kUseReference;
    }
    const SlidingFit::Solved solved = sums.solve(order, window[0], window[n - 1], kClockHz, out);
    if (solved != SlidingFit::Solved::kDrifted) return solved;
    ++rebuilt;
    --slid;
    if (!sums.rebuild(window, n)) return SlidingFit::Solved::kUseReference;
    return sums.solve(order, window[0], window[n - 1], kClockHz, out);
  }
};

void expect_same_k(const FitWindow& window, const SkipEventWindow& reference, std::uint64_t at) {
  ASSERT_EQ(window.size(), reference.size()) << "event " << at;
  for (std::uint32_t i = 0; i < reference.size(); ++i) {
    ASSERT_EQ(window[i].ticks, reference[i].ticks) << "event " << at << ", K[" << i << "]";
    ASSERT_EQ(window[i].edge, reference[i].edge) << "event " << at << ", K[" << i << "]";
  }
}

TEST(SlidingFit, TheWindowSelectsWhatSkipEventWindowSelects) {
  std::mt19937 random(7);
  for (const std::uint32_t n : {2u, 5u, 16u, 64u}) {
    for (const std::uint32_t skip : {0u, 1u, 3u, 10u}) {
      FitWindow window;
      SkipEventWindow reference;
      window.configure(n, skip);
      reference.configure(n, skip);
      Stream stream(n * 31 + skip, 1000, 0);
      for (std::uint64_t e = 0; e < 20000; ++e) {
        const auto roll = random() % 1000;
        if (roll == 0) {
          window.reset();
          reference.reset();
        } else if (roll < 4) {
          window.count_lost(roll * 7u);
          reference.count_lost(roll * 7u);
        }
        const EdgeEvent event = stream.next();
        window.push(event);
        reference.push(event);
        expect_same_k(window, reference, e);
        if (HasFatalFailure()) return;
      }
    }
  }
}

// The stream through FitWindow and the sliding sums, compared with the reference after
// every event; returns the worst difference.
struct StreamRun {
  double worst = 0.0;
  std::uint64_t slid = 0;
  std::uint64_t rebuilt = 0;
  std::uint64_t compared = 0;
  std::uint64_t referred = 0;  // left to the reference: poorly conditioned or not determined
};

StreamRun run_stream(std::uint32_t n, std::uint32_t order, std::uint32_t skip, std::uint64_t events,
                     std::int64_t first_ticks, std::int64_t first_edge, std::uint32_t seed,
                     bool disturb) {
  FitWindow window;
  window.configure(n, skip);
  Follower follower;
  follower.sums.configure(order);
  Stream stream(seed, first_ticks, first_edge);
  std::mt19937 random(seed + 1);
  StreamRun run;
  for (std::uint64_t e = 0; e < events; ++e) {
    if (disturb) {
      const auto roll = random() % 5000;
      if (roll == 0) window.reset();
      if (roll == 1) window.count_lost(3);
      if (roll == 2) {
        skip = (skip + 1) % 4;  // a new skip: the window is configured anew
        window.configure(n, skip);
      }
    }
    window.push(stream.next());
    // Most samples see one event, some several (up to more than the journal holds).
    if (disturb && random() % 4 == 0) continue;
    const std::uint32_t size = window.size();
    const std::uint32_t fit_order = std::min(order, size - 1);
    if (fit_order == 0) continue;
    TickPolynomial fit;
    const SlidingFit::Solved solved = follower.fit(window, fit_order, fit);
    EXPECT_NE(solved, SlidingFit::Solved::kDrifted) << "event " << e;
    if (solved != SlidingFit::Solved::kYes) {
      ++run.referred;
      continue;
    }
    const Reference ref = reference_fit(window, size, fit_order);
    EXPECT_TRUE(ref.ok) << "event " << e << ": the sums fitted what the reference refuses";
    if (!ref.ok) continue;
    const auto span = static_cast<double>(wrapping_sub(window[0].ticks, window[size - 1].ticks));
    for (const double dt : {0.0, -0.5 * span, -span}) {
      const Difference d = difference(ref, fit, dt);
      run.worst = std::max(run.worst, d.worst());
    }
    ++run.compared;
  }
  run.slid = follower.slid;
  run.rebuilt = follower.rebuilt;
  return run;
}

TEST(SlidingFit, EqualsAFitFromScratchOnLongStreams) {
  double worst = 0.0;
  for (const std::uint32_t n : {3u, 5u, 12u, 33u, 64u}) {
    for (std::uint32_t order = 1; order <= 3; ++order) {  // 4: always the reference
      for (const std::uint32_t skip : {0u, 3u}) {
        const StreamRun run = run_stream(n, order, skip, 30000, 0, 0, n + order + skip, true);
        EXPECT_LE(run.worst, kTolerance) << "n " << n << " m " << order << " skip " << skip;
        worst = std::max(worst, run.worst);
        // It slid: from n = 12 on (where time stamping slides) most refits are slides.
        if (n >= 12) {
          EXPECT_GT(run.slid, run.rebuilt) << "n " << n << " m " << order << " skip " << skip;
        }
        EXPECT_GT(run.compared, 10000u)
            << "n " << n << " m " << order << " skip " << skip << ": referred " << run.referred;
      }
    }
  }
  RecordProperty("worst_relative", as_text(worst));
}

TEST(SlidingFit, HugeCountsAndTimes) {
  // Counts near 2^40 and ticks near 2^52 (7 years at 20 MHz): the sums see only differences.
  const std::int64_t edge = std::int64_t{1} << 40;
  const std::int64_t ticks = std::int64_t{1} << 52;
  for (const std::uint32_t order : {2u, 3u}) {
    const StreamRun up = run_stream(64, order, 0, 20000, ticks, edge, 11, true);
    EXPECT_LE(up.worst, kTolerance) << "m " << order;
    const StreamRun down = run_stream(64, order, 1, 20000, -ticks, -edge, 12, true);
    EXPECT_LE(down.worst, kTolerance) << "m " << order;
    EXPECT_GT(up.slid, up.rebuilt);
  }
}

TEST(SlidingFit, NoDriftAfterAMillionSlides) {
  // One event per refit, no disturbance: 10^6 slides of a 64-event, order-3 window.
  const StreamRun run = run_stream(64, 3, 0, 1000000, 123456789, -5000, 3, false);
  EXPECT_LE(run.worst, kTolerance);
  EXPECT_GT(run.slid, 900000u);
  RecordProperty("worst_relative", as_text(run.worst));
}

TEST(SlidingFit, TheComparisonSeesASlideThatForgetsAnEvent) {
  // The test's own check: sums that miss one removal must fail it.
  FitWindow window;
  window.configure(33, 0);
  SlidingFit sums;
  sums.configure(2);
  Stream stream(5, 0, 0);
  for (int i = 0; i < 40; ++i) window.push(stream.next());
  ASSERT_TRUE(sums.rebuild(window, window.size()));
  window.clear_journal();
  window.push(stream.next());
  FitWindow::Change change = window.journal(0);
  change.removes = false;  // the oldest stays in the sums
  ASSERT_TRUE(sums.slide(change));
  TickPolynomial fit;
  ASSERT_EQ(sums.solve(2, window[0], window[32], kClockHz, fit), SlidingFit::Solved::kYes);
  const Reference ref = reference_fit(window, window.size(), 2);
  ASSERT_TRUE(ref.ok);
  EXPECT_GT(difference(ref, fit, 0.0).worst(), 1e3 * kTolerance);
}

TEST(SlidingFit, OneEdgeGivesExactlyTheConstantFit) {
  // Vibration across one edge crosses it up and down: every event of K can be that edge. The
  // reference then fits exactly 0, so the clamp to the count interval sees the edge itself;
  // the slid sums must give exactly 0 too, not a rounding residue below it (which flipped
  // CLAMPED in compare's vibration scenario at n = 64, sigma = 2). With skip 2 the stored
  // events are one edge and the others elsewhere: the sums were last rebuilt relative to an
  // unstored latest event 3 counts away, so the residue is not an exact power-of-two scaling.
  FitWindow window;
  window.configure(16, 2);
  Follower follower;
  follower.sums.configure(3);
  std::mt19937 random(9);
  std::int64_t ticks = 0;
  const std::int64_t edge = (std::int64_t{1} << 40) + 7;
  std::uint64_t constant_fits = 0;
  for (int i = 0; i < 3000; ++i) {
    ticks += 300 + static_cast<std::int64_t>(random() % 5000);
    window.push({ticks, i % 3 == 0 ? edge : edge + 3});
    if (window.size() < 4) continue;
    TickPolynomial fit;
    if (follower.fit(window, 3, fit) != SlidingFit::Solved::kYes) continue;
    bool one_edge = true;
    for (std::uint32_t k = 0; k < window.size(); ++k) one_edge = one_edge && window[k].edge == edge;
    if (!one_edge) continue;
    ++constant_fits;
    const PolynomialAtZero at = fit.at(12345.0);
    EXPECT_EQ(at.position, 0.0) << "event " << i;
    EXPECT_EQ(at.velocity, 0.0) << "event " << i;
    EXPECT_EQ(at.acceleration, 0.0) << "event " << i;
  }
  EXPECT_GT(constant_fits, 500u);
  EXPECT_GT(follower.slid, follower.rebuilt);
}

TEST(SlidingFit, EdgesFarApartAreNeverSlidAndDoNotOverflow) {
  // A glitched register (fuzz_event_batch_cdr found it): edges 2^56 apart in one window. Their
  // squares would overflow int64, so the integer sums (all_at) must not be kept for them, and
  // such a window is rebuilt every time, not slid. UBSan (scripts/test's sanitize stage)
  // reports the overflow this once was.
  FitWindow window;
  window.configure(8, 0);
  Follower follower;
  follower.sums.configure(2);
  const std::int64_t far = std::int64_t{1} << 56;
  std::uint64_t fits = 0;
  for (int i = 0; i < 64; ++i) {
    window.push({1000 + 250 * i, (i % 5 == 0 ? -far : far) + i});
    if (window.size() < 4) continue;
    TickPolynomial fit;
    if (follower.fit(window, 2, fit) != SlidingFit::Solved::kYes) continue;
    ++fits;
    const PolynomialAtZero at = fit.at(0.0);
    EXPECT_TRUE(std::isfinite(at.position) && std::isfinite(at.velocity)) << "event " << i;
  }
  EXPECT_EQ(follower.slid, 0u);
  EXPECT_GT(follower.rebuilt, 0u);
  RecordProperty("fits", static_cast<int>(fits));
}

TEST(SlidingFit, RefusesWhatTheReferenceRefuses) {
  // Two distinct times cannot carry an order-2 fit, nor all-equal ones an order-1 fit.
  FitWindow window;
  window.configure(16, 0);
  for (int i = 0; i < 16; ++i) window.push({1000 + (i < 8 ? 0 : 50), i});
  SlidingFit sums;
  sums.configure(2);
  ASSERT_TRUE(sums.rebuild(window, window.size()));
  TickPolynomial fit;
  EXPECT_EQ(sums.solve(2, window[0], window[15], kClockHz, fit), SlidingFit::Solved::kUseReference);
  EXPECT_FALSE(reference_fit(window, 16, 2).ok);
  EXPECT_EQ(sums.solve(1, window[0], window[15], kClockHz, fit), SlidingFit::Solved::kYes);
  // Order 4 is always left to the reference, even on evenly spread events.
  FitWindow even;
  even.configure(16, 0);
  for (int i = 0; i < 16; ++i) even.push({1000 + 100 * i, i});
  SlidingFit quartic;
  quartic.configure(4);
  ASSERT_TRUE(quartic.rebuild(even, even.size()));
  EXPECT_EQ(quartic.solve(4, even[0], even[15], kClockHz, fit), SlidingFit::Solved::kUseReference);
  EXPECT_EQ(quartic.solve(3, even[0], even[15], kClockHz, fit), SlidingFit::Solved::kYes);
  FitWindow flat;
  flat.configure(4, 0);
  for (int i = 0; i < 4; ++i) flat.push({1000, i});
  EXPECT_FALSE(sums.rebuild(flat, flat.size()));
}

}  // namespace
}  // namespace edgestamp
