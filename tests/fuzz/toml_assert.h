// Force-included (-include) into every source of the fuzz build, before toml++.
//
// The fuzz build compiles toml++ header-only and without NDEBUG, so toml++'s internal
// TOML_ASSERTs are live. Those in its parser (parser.inl) are preconditions between the
// parser's own functions, and toml++ 3.3.0 (Debian bookworm's) violates several of them
// on malformed input, each time before reporting a normal parse_error:
//   "[\0", "[[[1]]]", "[[="   parse_key() entered on a non-key character (upstream PR 301)
//   "a = [1, }2]"             parse_value() entered on a value terminator
// Debian's libtomlplusplus.so, which forage links, is built with NDEBUG by gcc, where
// these asserts and the assumes they become are compiled out: it gives the parse_error.
// So the fuzz build does the same for parser.inl (no check, and no assume either, so no
// UB is introduced), and keeps every other toml++ assertion (the node, array and table
// API forage calls) fatal: one failing there is a finding.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>

inline void ForageFuzzTomlAssertFailed(const char* expr, const char* file, int line) {
  const size_t n = std::strlen(file);
  constexpr char kParser[] = "parser.inl";
  if (n >= sizeof(kParser) - 1 && std::strcmp(file + n - (sizeof(kParser) - 1), kParser) == 0) {
    return;
  }
  std::fprintf(stderr, "%s:%d: toml++ assertion failed: %s\n", file, line, expr);
  std::abort();
}

#define TOML_ASSERT(expr) \
  ((expr) ? static_cast<void>(0) : ForageFuzzTomlAssertFailed(#expr, __FILE__, __LINE__))
