// Loss, reordering and duplicate counting against streams whose damage is known by construction.
#include "tools/bridge/seq_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace tp::bridge {
namespace {

using R = SeqTracker::Result;

TEST(SeqTrackerTest, CountsNothingOnACleanStream) {
  SeqTracker t;
  for (uint64_t s = 100; s < 1100; ++s) EXPECT_EQ(t.Observe(s), R::kNew);
  EXPECT_EQ(t.lost(), 0);
  EXPECT_EQ(t.reordered(), 0);
  EXPECT_EQ(t.duplicates(), 0);
}

TEST(SeqTrackerTest, CountsGapsAndTakesBackLateArrivals) {
  SeqTracker t;
  t.Observe(0);
  EXPECT_EQ(t.Observe(4), R::kNew);  // 1, 2, 3 missing
  EXPECT_EQ(t.lost(), 3);
  EXPECT_EQ(t.Observe(2), R::kLate);
  EXPECT_EQ(t.lost(), 2);
  EXPECT_EQ(t.reordered(), 1);
  EXPECT_EQ(t.Observe(2), R::kDuplicate);
  EXPECT_EQ(t.Observe(4), R::kDuplicate);
  EXPECT_EQ(t.duplicates(), 2);
  EXPECT_EQ(t.lost(), 2);
}

TEST(SeqTrackerTest, DropsWhatIsOlderThanTheWindowAndRefusesHugeJumps) {
  SeqTracker t;
  t.Observe(10);
  t.Observe(10 + SeqTracker::kWindow + 5);
  EXPECT_EQ(t.Observe(11), R::kTooOld);  // cannot tell late from duplicate: dropped, stays lost
  EXPECT_EQ(t.lost(), SeqTracker::kWindow + 4);
  EXPECT_EQ(t.Observe(5), R::kTooOld);   // before the first one seen
  EXPECT_EQ(t.Observe(10 + SeqTracker::kWindow + 5 + SeqTracker::kMaxJump + 1), R::kJump);
  EXPECT_EQ(t.lost(), SeqTracker::kWindow + 4);  // the jump changed nothing
  EXPECT_EQ(t.Observe(10 + SeqTracker::kWindow + 6), R::kNew);
}

TEST(SeqTrackerTest, ADatagramOlderThanTheFirstOneIsLateNotLost) {
  SeqTracker t;
  t.Observe(10);
  EXPECT_EQ(t.Observe(9), R::kLate);  // overtaken right at the start
  EXPECT_EQ(t.Observe(9), R::kDuplicate);
  EXPECT_EQ(t.lost(), 0);
  EXPECT_EQ(t.reordered(), 1);
  t.Observe(12);
  EXPECT_EQ(t.Observe(11), R::kLate);
  EXPECT_EQ(t.lost(), 0);
}

TEST(SeqTrackerTest, ResetStartsANewStreamButKeepsTotals) {
  SeqTracker t;
  t.Observe(0);
  t.Observe(3);
  t.Reset();
  EXPECT_EQ(t.Observe(0), R::kNew);  // not a duplicate, not a reorder
  EXPECT_EQ(t.Observe(1), R::kNew);
  EXPECT_EQ(t.lost(), 2);
  EXPECT_EQ(t.reordered(), 0);
}

// A long stream with random drops, local reordering (displacement below the window) and
// duplicates: the counters equal what was done to it.
TEST(SeqTrackerTest, MatchesTheDamageDoneToARandomStream) {
  std::mt19937_64 rng(2024);
  const int n = 50000;
  std::vector<uint64_t> wire;
  int dropped = 0;
  for (int s = 0; s < n; ++s) {
    if (s != 0 && s != n - 1 && rng() % 20 == 0) {
      ++dropped;
      continue;
    }
    wire.push_back(static_cast<uint64_t>(s));
  }
  // Reorder inside blocks of 50 (displacement < kWindow), then duplicate 1 %.
  for (size_t b = 1; b + 50 < wire.size(); b += 50) std::shuffle(wire.begin() + b, wire.begin() + b + 50, rng);
  std::vector<uint64_t> sent;
  int dups = 0;
  for (uint64_t s : wire) {
    sent.push_back(s);
    if (rng() % 100 == 0) {
      sent.push_back(s);
      ++dups;
    }
  }
  // The last seq must arrive last so that every gap is closed.
  sent.push_back(n - 1);
  ++dups;
  SeqTracker t;
  for (uint64_t s : sent) t.Observe(s);
  EXPECT_EQ(t.lost(), dropped);
  EXPECT_EQ(t.duplicates(), dups);
  // Every datagram that arrived after a higher one counts once as reordered.
  int late = 0;
  uint64_t highest = 0;
  std::vector<bool> seen(n, false);
  for (size_t i = 0; i < sent.size(); ++i) {
    const uint64_t s = sent[i];
    if (i > 0 && s < highest && !seen[s]) ++late;
    highest = std::max(highest, s);
    seen[s] = true;
  }
  EXPECT_EQ(t.reordered(), late);
  EXPECT_GT(late, 1000);
}

}  // namespace
}  // namespace tp::bridge
