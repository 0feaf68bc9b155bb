#pragma once
// Counts every global operator new in a test program, so a test can show that a real-time call
// allocates nothing. alloc_counter.cpp replaces all the global operator new / delete forms
// (plain, array, aligned; sized deletes) with malloc-based ones that count: link the object
// library chicane_alloc_counter into the test program (tests/common/CMakeLists.txt), which then
// counts for the whole process. Works under AddressSanitizer too: the replacements allocate with
// malloc / aligned_alloc, which ASan still intercepts and checks.
//
// The count is process-wide (all threads): measure only where no other thread allocates.

namespace chicane::test {

/// Calls of any global operator new in this process since it started.
long AllocationCount();

/// How many times `f()` calls a global operator new.
template <typename F>
long AllocationsDuring(F&& f) {
  const long before = AllocationCount();
  f();
  return AllocationCount() - before;
}

}  // namespace chicane::test
