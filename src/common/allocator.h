#pragma once
// Keeps glibc malloc from returning memory to the OS between training steps.
// LibTorch's CPU allocator calls malloc; tensors above glibc's mmap threshold
// (128 KiB at start, e.g. a [2000, 64] float activation) are otherwise mapped
// and unmapped on every step, and each step pays the page faults again
// (measured: BC at batch 1000 takes 0.55 instead of 0.78 ms per step).
namespace stablebc {

/// Call once at program start, before any tensor is allocated.
void tune_allocator();

}  // namespace stablebc
