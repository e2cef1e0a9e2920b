// BBLIB_CHECK: aborts on a broken invariant (a programmer error). User input never reaches one.
#pragma once

#include <cstdio>
#include <cstdlib>

#define BBLIB_CHECK(cond)                                                          \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                \
    }                                                                              \
  } while (0)
