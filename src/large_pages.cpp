#include "large_pages.hpp"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace qbal {

PageSpan whole_pages(void* data, std::size_t bytes, std::size_t page_bytes) {
  const auto first = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (first + page_bytes - 1) & ~(page_bytes - 1);
  const std::uintptr_t end = (first + bytes) & ~(page_bytes - 1);
  if (data == nullptr || end <= begin) return {};
  return {reinterpret_cast<std::byte*>(begin), end - begin};
}

void prefer_large_pages(void* data, std::size_t bytes) noexcept {
#if defined(MADV_HUGEPAGE)
  constexpr std::size_t large_page_bytes = std::size_t{2} << 20;
  if (bytes < large_page_bytes) return;
  const long page = sysconf(_SC_PAGESIZE);
  if (page <= 0) return;
  const PageSpan span = whole_pages(data, bytes, static_cast<std::size_t>(page));
  // A refusal (EINVAL where huge pages are compiled out) leaves ordinary pages: the advice's point.
  if (span.bytes > 0) (void)madvise(span.begin, span.bytes, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace qbal
