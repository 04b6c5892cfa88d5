// "Did you mean": edit distance and the closest candidate.
#include "sim/suggest.hpp"

#include <gtest/gtest.h>

namespace explore {
namespace {

TEST(Suggest, EditDistanceCountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(editDistance("", ""), 0u);
  EXPECT_EQ(editDistance("run", "run"), 0u);
  EXPECT_EQ(editDistance("rnu", "run"), 2u);
  EXPECT_EQ(editDistance("--seeed", "--seed"), 1u);
  EXPECT_EQ(editDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(editDistance("", "abc"), 3u);
}

TEST(Suggest, OnlyACloseCandidateIsSuggested) {
  const std::vector<std::string> worlds = {"corridor", "decks", "forest", "garage", "hillside", "office"};
  EXPECT_EQ(closestName("corridr", worlds), "corridor");
  EXPECT_EQ(closestName("forrest", worlds), "forest");
  EXPECT_EQ(closestName("moon", worlds), "");
  EXPECT_EQ(closestName("forest", worlds), "");  // an exact name is no misspelling
  EXPECT_EQ(didYouMean("garag", worlds), " (did you mean 'garage'?)");
  EXPECT_EQ(didYouMean("xyz", worlds), "");
}

}  // namespace
}  // namespace explore
