// The build's version: CMake's project() number and `git describe` of the
// source tree at build time ("0.1.0 (git 8cfadca-dirty)"), or "not built from
// git" for a tarball build. Every binary's --version, marca-fw's start banner
// and timing report, and the simulator's summary.json carry it.
#pragma once

#include <string_view>

namespace marca::version {
[[nodiscard]] std::string_view number() noexcept;  // "0.1.0"
[[nodiscard]] std::string_view source() noexcept;  // "git v0.1.0-12-g8cfadca" / "not built from git"
[[nodiscard]] std::string_view text() noexcept;    // "0.1.0 (git ...)"
}  // namespace marca::version
