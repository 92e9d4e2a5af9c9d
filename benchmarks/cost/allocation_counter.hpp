// Counts heap allocations of the whole process (malloc is replaced in
// allocation_counter.cpp), so benchmarks can report allocations per update as a counter.
#pragma once

#include <cstdint>

namespace edgestamp::bench {

std::uint64_t allocations();

}  // namespace edgestamp::bench
