#include "stablebc/common/allocator.h"

#include <malloc.h>

namespace stablebc {

void tune_allocator() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // serve tensors up to 256 MiB from the heap
  mallopt(M_TRIM_THRESHOLD, 512 << 20);  // keep up to 512 MiB of freed heap for reuse
  mallopt(M_TOP_PAD, 64 << 20);          // grow the heap in 64 MiB steps
}

}  // namespace stablebc
