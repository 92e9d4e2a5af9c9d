// Counts the heap allocations of the whole process, for the real-time tests (no allocation
// in update()) and the cost benchmark (allocations per update). Linking the library replaces
// malloc, calloc, realloc, memalign, aligned_alloc and posix_memalign with counting wrappers
// around glibc's: operator new, Eigen and a dlopen'ed plugin all allocate through them.
#pragma once

#include <cstdint>

namespace edgestamp {

// false under ASan or TSan: they own malloc, and a second replacement breaks their allocator
// (ASan aborts at start-up), so nothing is replaced there and allocations() stays 0.
bool allocation_counting();

// Allocations since the process started, from every thread.
std::uint64_t allocations();

}  // namespace edgestamp
