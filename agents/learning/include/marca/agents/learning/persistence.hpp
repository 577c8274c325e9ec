// The learner file format (little-endian), shared by save()/load() and the
// tests: a 56-byte header, the table(s), the visit counts, a CRC-32 over all
// of it. docs/learning.md gives the layout and the two-copy protocol.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "marca/agents/learning/learner.hpp"

namespace marca::agents::learning {

inline constexpr std::array<std::uint8_t, 8> kFileMagic{'M', 'A', 'R', 'C', 'A', 'Q', 'T', 'B'};
inline constexpr std::uint32_t kFileVersion = 1;
inline constexpr std::size_t kFileHeaderBytes = 56;

// Bytes of a file holding `tables` tables of states x actions.
[[nodiscard]] constexpr std::size_t learner_file_bytes(std::size_t states, std::size_t actions,
                                                       std::size_t tables) noexcept {
  return kFileHeaderBytes + tables * states * actions * (8U + 4U) + 4U;
}

// CRC-32 (IEEE 802.3, reflected 0xEDB88320, as zlib): continue with the
// previous result as `crc` (0 to start).
[[nodiscard]] std::uint32_t crc32(const std::uint8_t* data, std::size_t n,
                                  std::uint32_t crc = 0) noexcept;

// The checks load() makes on one copy's bytes, in this order: size, magic,
// version, declared shape vs size, CRC, algorithm, shape vs the learner,
// epsilon and Q values finite. `reason` says what failed (empty when valid).
struct FileCheck {
  bool valid{false};
  std::uint64_t seq{0};
  std::string reason{};
};
[[nodiscard]] FileCheck check_learner_file(std::span<const std::uint8_t> bytes, Algorithm algorithm,
                                           std::size_t states, std::size_t actions,
                                           std::size_t tables);

}  // namespace marca::agents::learning
