#pragma once
// Counting CHOLMOD's own heap allocations in a test (C++'s operator new does not see them: CHOLMOD
// calls malloc, calloc and realloc through SuiteSparse_config). While a CholmodAllocationCounter
// lives, those go through counting wrappers; its destructor restores CHOLMOD's.
//   { test::CholmodAllocationCounter count;  ...code under test...;  EXPECT_EQ(count.allocations(), 0); }
#include <atomic>
#include <cstdlib>

#include <SuiteSparse_config.h>

namespace fps::test {

class CholmodAllocationCounter {
 public:
  CholmodAllocationCounter()
      : malloc_(SuiteSparse_config.malloc_func),
        calloc_(SuiteSparse_config.calloc_func),
        realloc_(SuiteSparse_config.realloc_func) {
    Count() = 0;
    SuiteSparse_config.malloc_func = [](size_t n) {
      ++Count();
      return std::malloc(n);
    };
    SuiteSparse_config.calloc_func = [](size_t n, size_t k) {
      ++Count();
      return std::calloc(n, k);
    };
    SuiteSparse_config.realloc_func = [](void* p, size_t n) {
      ++Count();
      return std::realloc(p, n);
    };
  }
  ~CholmodAllocationCounter() {
    SuiteSparse_config.malloc_func = malloc_;
    SuiteSparse_config.calloc_func = calloc_;
    SuiteSparse_config.realloc_func = realloc_;
  }
  CholmodAllocationCounter(const CholmodAllocationCounter&) = delete;
  CholmodAllocationCounter& operator=(const CholmodAllocationCounter&) = delete;
  long allocations() const { return Count().load(); }

 private:
  static std::atomic<long>& Count() {
    static std::atomic<long> n{0};
    return n;
  }
  void* (*malloc_)(size_t);
  void* (*calloc_)(size_t, size_t);
  void* (*realloc_)(void*, size_t);
};

}  // namespace fps::test
