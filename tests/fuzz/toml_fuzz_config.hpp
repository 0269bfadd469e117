// Force-included into the fuzz build (tests/fuzz/CMakeLists.txt) before toml++.
//
// toml++ 3.3.0's internal TOML_ASSERT_ASSUME checks fire on some malformed input (e.g. "[\x01",
// tests/fuzz/regressions/toml_assert_parse_key_control_char.toml; docs/robustness.md). The
// Debian libtomlplusplus.so that vdwsph links is built with GCC and NDEBUG, where those macros
// expand to nothing (GCC 12 has no __builtin_assume), and the parser goes on to raise its
// parse_error. Expanding them to nothing here too makes the fuzzer explore what production runs,
// instead of stopping at every input that trips a debug-only assertion.
#pragma once
#define TOML_ASSERT(expr) static_cast<void>(0)
