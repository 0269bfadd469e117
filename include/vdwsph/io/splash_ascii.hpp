// SPLASH ASCII particle dump: `#` header lines, then one whitespace-separated row per particle
// with the columns of kSplashColumns. Read by Debian's `splash` (ASCII is its default format).
//
// Header lines, in this order and why:
//   # <time, %.16e> : time       SPLASH takes the first number of the first header line that
//                                 holds a '.' as the dump time
//   # vdwsph <version> ..., # step: <n>, # N: <n>, # box_length: <L>
//                                 lines that start with a word, so SPLASH reads no number there
//   # [ x ] [ y ] [ vx ] ...      bracketed column labels, SPLASH's unambiguous label style;
//                                 x, y, vx, vy, mass, h, rho are names it maps to coordinates,
//                                 velocity, particle mass, smoothing length and density, which
//                                 enables rendering without a `columns` file
// Values are written with 17 significant digits, enough to recover every double exactly.
#pragma once

#include <array>
#include <filesystem>

#include "vdwsph/snapshot.hpp"

namespace vdw::io {

inline constexpr std::array<const char *, 10> kSplashColumns = {"x", "y",   "vx", "vy", "mass",
                                                                "h", "rho", "T",  "p",  "u"};

// Writes the dump atomically (tmp + rename). Throws std::invalid_argument when the arrays of `s`
// that are written differ in length (names the field), std::runtime_error when the file cannot
// be written.
void write_splash_ascii(const std::filesystem::path &file, const Snapshot &s);

} // namespace vdw::io
