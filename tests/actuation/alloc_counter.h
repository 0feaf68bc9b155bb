#pragma once
// Counts every global operator new in the test program (alloc_counter.cpp replaces it), so a test
// can show that a real-time call allocates nothing.
namespace chicane::actuation::testing {
long AllocationCount();
}
