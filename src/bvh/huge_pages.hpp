// Large build arrays on transparent huge pages. Where the kernel hands them
// out on request only (Linux's "madvise" mode, common on servers and VMs),
// every 4 KB page of a fresh array is a fault of its own when first
// written: measured here, building bvh8 over a million triangles took 83,000
// faults and a third of its time in the kernel. Asked for before the
// first write, a 2 MB page is one fault; Embree's allocator asks the same.
#pragma once

#include <cstddef>
#include <vector>

namespace rtaccel::bvh {

// Advises the whole 2 MB pages inside [data, data + bytes) to be huge pages;
// nothing where the system has none or the range holds no whole one.
void advise_huge_pages(void* data, std::size_t bytes);

// reserve(count), the new storage advised before anything is written to it
// (resize and push_back after it then fault huge pages in).
template <class T, class Allocator>
void reserve_on_huge_pages(std::vector<T, Allocator>& array, std::size_t count) {
  if (count <= array.capacity()) return;
  array.reserve(count);
  advise_huge_pages(array.data() + array.size(), (array.capacity() - array.size()) * sizeof(T));
}

// resize(count) onto advised storage.
template <class T, class Allocator>
void resize_on_huge_pages(std::vector<T, Allocator>& array, std::size_t count) {
  reserve_on_huge_pages(array, count);
  array.resize(count);
}

}  // namespace rtaccel::bvh
