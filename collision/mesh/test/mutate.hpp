#pragma once
// Seeded byte mutations for loader fuzz tests: flip bits, overwrite, insert, delete, truncate.
#include <random>
#include <string>

namespace recede::collision::test {

inline std::string mutate(const std::string& in, std::mt19937_64& rng) {
  std::string s = in;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    if (s.empty()) s.push_back(static_cast<char>(rng()));
    const std::size_t at = rng() % s.size();
    switch (rng() % 5) {
      case 0:
        s[at] = static_cast<char>(s[at] ^ (1 << (rng() % 8)));
        break;
      case 1:
        s[at] = static_cast<char>(rng());
        break;
      case 2:
        s.insert(at, 1 + rng() % 8, static_cast<char>(rng()));
        break;
      case 3:
        s.erase(at, 1 + rng() % 16);
        break;
      default:
        s.resize(at);
        break;
    }
  }
  return s;
}

}  // namespace recede::collision::test
