#pragma once
// Keep freed heap memory in the process, for the tools whose hot loop allocates and frees the
// same few megabytes many times (femdem run, femdem-rev).
//
// Why: the condensed REV tangent factorizes one sparse 3N x 3N system per Gauss point per
// Newton iteration (Eigen::SparseLU), which allocates and frees several large buffers each call.
// With glibc's defaults those buffers are mmap'ed and unmapped, or trimmed off the top of a
// thread's heap, every call, so every call pays page faults on fresh pages: measured with perf
// on the paper case (8 x 16 Q8, 400-grain REVs), 12 % of the run in the kernel's page-fault
// path and 42.6 s -> 28.8 s for its first increment on 2 threads with the two settings below
// (the same numbers to the last bit: only where the memory comes from changes).
//
// The price: memory freed after a peak stays with the process (its resident size does not go
// back down) up to the trim threshold. Other C libraries: nothing is changed.
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace femdem::cli {

inline void keep_freed_memory_in_process() {
#if defined(__GLIBC__)
  // Allocations below 256 MiB come from the heap (reused), not from fresh mmaps; up to 1 GiB
  // of free memory at the top of a heap is kept instead of being given back.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace femdem::cli
