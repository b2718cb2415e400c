// See malloc_tuning.h.
#include "sert/core/malloc_tuning.h"

#include <malloc.h>

namespace sert {

void SetMallocTunables() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace sert
