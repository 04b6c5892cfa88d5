#pragma once
// "Did you mean ...?" for misspelled names: the closest candidate by edit distance.
#include <string>
#include <vector>

namespace explore {

// Levenshtein distance (insertions, deletions, substitutions; case-sensitive).
std::size_t editDistance(const std::string& a, const std::string& b);

// The candidate closest to `word`, when it is close enough to be a misspelling of it
// (distance at most max(2, |word| / 3)); "" otherwise. Ties: the first in `candidates`.
std::string closestName(const std::string& word, const std::vector<std::string>& candidates);

// " (did you mean 'X'?)" for closestName, or "" when there is none.
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace explore
