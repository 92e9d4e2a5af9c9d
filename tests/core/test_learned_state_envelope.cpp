// A learned table is bound to the encoder it was learned on (issue 14, item 1): the host's
// envelope names the axis, estimator, strategy, counts_per_rev and the encoder's identity, and
// a checksum covers the file. Anything that does not match is refused in one line naming the
// file, the line and both values, and the file is kept as it was.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "edgestamp/core/axis_chain.hpp"
#include "edgestamp/core/error.hpp"
#include "edgestamp/core/learned_state.hpp"
#include "expect_throw.hpp"
#include "file_text.hpp"
#include "learner.hpp"
#include "temp_dir.hpp"

namespace edgestamp {
namespace {

namespace fs = std::filesystem;
using test::chain_of;
using test::Learner;

const char* const kEncoder =
    "type=simulated lines=100 clock_hz=20000000 counter_bits=32 timestamp_bits=32 "
    "errors.cycle_deg=3 errors.pulse_width_deg=7 errors.phase_deg=2 "
    "errors.eccentricity_arcmin=0 errors.seed=3";

LearnedStateOwner axis0() { return {"0", "ts0_cal", "time_stamping", 400.0, kEncoder}; }

// Saves "table of axis 0" as `owner` learned it, in a file of `dir`.
std::string saved_table(const test::TempDir& dir, const LearnedStateOwner& owner) {
  const std::string file = (dir.path() / "cal.txt").string();
  std::vector<Learner*> learners;
  AxisChain chain = chain_of(learners, 1);
  learners[0]->learned_ = "table of axis 0\n";
  EXPECT_EQ(save_learned_state(chain, {{file, owner}}), 1u);
  return file;
}

// Loads `file` as `owner`: refused with `message` (one line, naming the file), nothing
// restored, the file byte for byte as it was.
void expect_refused(const std::string& file, const LearnedStateOwner& owner,
                    const std::string& message) {
  const std::string before = test::file_text(file);
  std::vector<Learner*> learners;
  AxisChain chain = chain_of(learners, 1);
  test::expect_throw<Error>(
      [&] {
        load_learned_state(chain, {{file, owner}});
      },
      {file + ": " + message});
  EXPECT_EQ(learners[0]->restored_, "") << "a refused table was restored";
  EXPECT_EQ(test::file_text(file), before) << "a refused table was changed";
}

TEST(LearnedStateEnvelope, TheSameAxisRestoresExactlyWhatWasLearned) {
  const test::TempDir dir;
  const std::string file = saved_table(dir, axis0());
  const std::string text = test::file_text(file);
  EXPECT_EQ(text.rfind("# edgestamp learned state 1\n# axis 0\n# estimator ts0_cal\n"
                       "# strategy time_stamping\n# counts_per_rev 400\n# encoder " +
                           encoder_fingerprint(kEncoder) + " " + kEncoder + "\n# checksum fnv1a64 ",
                       0),
            0u)
      << text;
  std::vector<Learner*> learners;
  AxisChain chain = chain_of(learners, 1);
  load_learned_state(chain, {{file, axis0()}});
  EXPECT_EQ(learners[0]->restored_, "table of axis 0\n");
}

// The case of the issue: axis 1 (same counts_per_rev) given axis 0's table.
TEST(LearnedStateEnvelope, AnotherAxissTableIsRefusedNamingBothAxes) {
  const test::TempDir dir;
  const std::string file = saved_table(dir, axis0());
  LearnedStateOwner axis1 = axis0();
  axis1.axis = "1";
  expect_refused(file, axis1, "line 2: written for axis 0, this is axis 1");
}

TEST(LearnedStateEnvelope, AnotherEstimatorStrategyOrCountsPerRevIsRefused) {
  const test::TempDir dir;
  const std::string file = saved_table(dir, axis0());
  LearnedStateOwner other = axis0();
  other.estimator = "ts1_cal";
  expect_refused(file, other, "line 3: written for estimator ts0_cal, this is estimator ts1_cal");
  other = axis0();
  other.strategy = "edge_time";
  expect_refused(file, other,
                 "line 4: written for strategy time_stamping, this is strategy edge_time");
  other = axis0();
  other.counts_per_rev = 500.0;
  expect_refused(file, other, "line 5: written for counts_per_rev 400, this axis has 500");
}

// Another disc (seed), another capture (clock, widths), another resolution: the fingerprint
// differs, and the message says which key of the card changed.
TEST(LearnedStateEnvelope, AnotherEncoderIsRefusedNamingTheKeyThatChanged) {
  const test::TempDir dir;
  const std::string file = saved_table(dir, axis0());
  const std::string written = encoder_fingerprint(kEncoder);
  const auto with = [](const std::string& from, const std::string& to) {
    std::string encoder = kEncoder;
    encoder.replace(encoder.find(from), from.size(), to);
    return encoder;
  };
  for (const auto& [encoder, change] : std::vector<std::pair<std::string, std::string>>{
           {with("errors.seed=3", "errors.seed=4"), "card.errors.seed 3 -> 4"},
           {with("clock_hz=20000000", "clock_hz=10000000"), "card.clock_hz 20000000 -> 10000000"},
           {with("lines=100", "lines=125"), "card.lines 100 -> 125"},
           {with("timestamp_bits=32", "timestamp_bits=16"), "card.timestamp_bits 32 -> 16"}}) {
    LearnedStateOwner other = axis0();
    other.encoder = encoder;
    ASSERT_NE(encoder_fingerprint(encoder), written);
    expect_refused(file, other,
                   "line 6: encoder fingerprint " + written + " does not match this card's " +
                       encoder_fingerprint(encoder) + " (" + change + ")");
  }
}

// A hand-edited or truncated file: the checksum over the envelope and the body catches it
// (also an edit of the envelope that would make a foreign table pass).
TEST(LearnedStateEnvelope, AnEditedOrTruncatedTableIsRefusedByItsChecksum) {
  const test::TempDir dir;
  const std::string file = saved_table(dir, axis0());
  const std::string whole = test::file_text(file);
  const std::string checksum = "line 7: checksum mismatch: the table was edited or truncated";
  std::string edited = whole;
  edited[edited.size() - 2] = '9';  // "table of axis 0" -> "table of axis 9"
  std::ofstream(file, std::ios::binary | std::ios::trunc) << edited;
  expect_refused(file, axis0(), checksum);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << whole.substr(0, whole.size() - 5);
  expect_refused(file, axis0(), checksum);
  // The axis line changed by hand to pass for axis 1.
  std::string moved = whole;
  moved.replace(moved.find("# axis 0"), 8, "# axis 1");
  std::ofstream(file, std::ios::binary | std::ios::trunc) << moved;
  LearnedStateOwner axis1 = axis0();
  axis1.axis = "1";
  expect_refused(file, axis1, checksum);
  // Cut inside the envelope: the first missing line is named.
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      << whole.substr(0, whole.find("# strategy"));
  expect_refused(file, axis0(),
                 "line 4: expected '# strategy ...': the file was edited or "
                 "truncated; delete it to relearn");
  std::ofstream(file, std::ios::binary | std::ios::trunc) << "";
  expect_refused(file, axis0(), "line 1: file is empty; delete it to relearn");
}

// A table of the old format (the plugin's text alone, before the envelope): which encoder
// it was learned on is unknown, so it is refused with what to do.
TEST(LearnedStateEnvelope, AnOldFormatTableIsRefusedSayingHowToProceed) {
  const test::TempDir dir;
  const std::string file =
      dir.write("cal.txt", "edgestamp-edge-calibration 1\ncounts_per_rev 400\n0 0.1 0.1 9\n");
  expect_refused(file, axis0(),
                 "line 1: a table without the host's envelope (written before tables were bound "
                 "to their encoder): the encoder it was learned on is unknown; delete it to "
                 "relearn");
  std::ofstream(file, std::ios::binary | std::ios::trunc) << "# edgestamp learned state 2\n";
  expect_refused(file, axis0(),
                 "line 1: learned state of format '2', this edgestamp reads format 1; delete it "
                 "to relearn");
}

// The plugin numbers the lines of its own text; the message names the line of the file.
TEST(LearnedStateEnvelope, TheEstimatorsRefusalNamesTheLineOfTheFile) {
  const test::TempDir dir;
  const std::string file =
      dir.write("cal.txt", wrap_learned_state(axis0(), "table bad\nan edge\n"));
  expect_refused(file, axis0(), "line 9: a bad edge");
  EXPECT_EQ(unwrap_learned_state(file, axis0(), test::file_text(file)), "table bad\nan edge\n");
}

// Names with spaces or newlines (a compare scenario, a replay path) stay one word of one
// line: the envelope cannot be split, and the message stays one line.
TEST(LearnedStateEnvelope, NamesWithSpacesOrNewlinesStayOneLine) {
  const test::TempDir dir;
  LearnedStateOwner odd = axis0();
  odd.axis = "slow sine\nx=1%";
  const std::string file = saved_table(dir, odd);
  EXPECT_NE(test::file_text(file).find("# axis slow%20sine%0Ax%3D1%25\n"), std::string::npos);
  std::vector<Learner*> learners;
  AxisChain chain = chain_of(learners, 1);
  load_learned_state(chain, {{file, odd}});
  EXPECT_EQ(learners[0]->restored_, "table of axis 0\n");
  expect_refused(file, axis0(), "line 2: written for axis slow%20sine%0Ax%3D1%25, this is axis 0");
}

TEST(LearnedStateEnvelope, ATableFarLargerThanTheAxisCanHaveIsNotRead) {
  const test::TempDir dir;
  LearnedStateOwner tiny = axis0();
  tiny.counts_per_rev = 4.0;  // at most 65 536 + 4 * 160 bytes
  const std::string file = dir.write("cal.txt", std::string(1 << 20, '#'));
  expect_refused(file, tiny,
                 "cannot be read: 1048576 bytes, more than a table of this axis can have (66176)");
}

}  // namespace
}  // namespace edgestamp
