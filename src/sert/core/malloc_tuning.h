// Start-up malloc tunables for every executable. On these machines a first-touch page fault
// costs 10-15 us per 4 KiB; returning memory to the kernel after every large free made one
// training step 7x slower. Keeping freed memory in the process avoids it.
#pragma once

namespace sert {

// mallopt(M_MMAP_THRESHOLD, 64 MiB); mallopt(M_TRIM_THRESHOLD, 1 GiB). Call first in main().
void SetMallocTunables();

}  // namespace sert
