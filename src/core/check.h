// Always-on invariant checks. A failed check is a bug in forage, not a user error:
// it prints both operands with file and line and aborts. User errors throw instead.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace forage::internal {
template <typename A, typename B>
[[noreturn]] void CheckFailed(const char* file, int line, const char* expr, const A& a,
                              const B& b) {
  std::ostringstream os;
  os << file << ":" << line << ": check failed: " << expr << " (" << a << " vs " << b << ")";
  std::fprintf(stderr, "%s\n", os.str().c_str());
  std::abort();
}
}  // namespace forage::internal

#define FORAGE_CHECK_OP(a, op, b)                                                \
  do {                                                                           \
    const auto& forage_a_ = (a);                                                 \
    const auto& forage_b_ = (b);                                                 \
    if (!(forage_a_ op forage_b_))                                               \
      ::forage::internal::CheckFailed(__FILE__, __LINE__, #a " " #op " " #b, forage_a_, \
                                      forage_b_);                                \
  } while (0)

#define FORAGE_CHECK_EQ(a, b) FORAGE_CHECK_OP(a, ==, b)
#define FORAGE_CHECK_LT(a, b) FORAGE_CHECK_OP(a, <, b)
#define FORAGE_CHECK_LE(a, b) FORAGE_CHECK_OP(a, <=, b)
#define FORAGE_CHECK_GE(a, b) FORAGE_CHECK_OP(a, >=, b)
#define FORAGE_CHECK(cond) FORAGE_CHECK_OP(static_cast<bool>(cond), ==, true)
