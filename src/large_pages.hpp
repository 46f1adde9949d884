#pragma once
// Fresh memory of hundreds of megabytes (a map's cells, its CSV text) backed by 2 MiB pages where
// the system offers them (Linux transparent huge pages, "always" or "madvise"). Each 4 KiB page of
// fresh memory costs a page fault on first touch; on a virtual machine a 1000 x 1000 map spent
// more time in those faults than in its own work (the whole run took 1.57 s before its cells and
// CSV buffers were advised, 0.34 s after, with its other changes; docs/performance.md).
// The advice stays with the address range until it is unmapped. glibc maps allocations over 32 MiB
// on their own and unmaps them when freed; a smaller one may lie in the heap, whose range then keeps
// the advice after the buffer is gone, which only lets the kernel use large pages there.
// Advice only: where large pages are off or unknown, nothing changes, and nothing fails.
#include <cstddef>

namespace qbal {

// The part of [data, data + bytes) that whole pages of `page_bytes` cover: its first byte is
// rounded up, its end down, to multiples of page_bytes (a power of two). Empty (size 0) when no
// whole page fits.
struct PageSpan {
  std::byte* begin = nullptr;
  std::size_t bytes = 0;
};
PageSpan whole_pages(void* data, std::size_t bytes, std::size_t page_bytes);

// Advises the kernel to back the whole pages of [data, data + bytes) with large pages, before
// they are first touched (reserve, advise, then fill). Ranges under 2 MiB are left alone.
void prefer_large_pages(void* data, std::size_t bytes) noexcept;

}  // namespace qbal
