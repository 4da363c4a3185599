// Large host buffers that are filled once from end to end: a volume's voxels, the packet caster's 16-bit copy.
//
// Why not a plain resize: a 512^3 float volume is 128k pages of 4 KiB, and every page's first touch is a fault.
// On a virtual machine such a fault can cost ~20 us, so allocating and zeroing the volume alone took 2.4 s there,
// most of the time it took to open a 500-slice series. A transparent huge page (2 MiB) is one fault for 512 of
// them. resize_fresh() therefore reserves the new buffer, advises the kernel to back it with huge pages (Linux
// madvise(MADV_HUGEPAGE); honoured when the system's THP mode is "madvise" or "always", ignored otherwise) and only
// then fills it, so the advice comes before the first touch.
#pragma once

#include <cstddef>
#include <vector>

namespace fdvr {

// madvise(MADV_HUGEPAGE) on the whole 2 MiB pages inside [p, p + bytes); a no-op where that does not exist.
void advise_huge_pages(void* p, std::size_t bytes);

// v = n copies of fill. A buffer that must grow is allocated anew with the huge-page advice before it is filled.
template <class T>
void resize_fresh(std::vector<T>& v, std::size_t n, T fill) {
  if (v.capacity() < n) {
    std::vector<T> fresh;
    fresh.reserve(n);
    advise_huge_pages(fresh.data(), n * sizeof(T));
    v.swap(fresh);
  }
  v.assign(n, fill);
}

}  // namespace fdvr
