// The main() of every program (the daemon, the tools, the benchmarks): run the program's
// body, and turn an exception that escaped it (a programming error in the option set-up,
// std::bad_alloc) into a named message and an abnormal end, as std::terminate would,
// instead of an unnamed crash.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>

namespace twinspin {

inline int guarded_main(const char* name, int (*body)(int, char**), int argc, char** argv) {
  try {
    return body(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", name, e.what());
    std::abort();
  }
}

}  // namespace twinspin
