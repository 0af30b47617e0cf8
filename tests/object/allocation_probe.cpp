// Replaces the global operator new of the object_test executable to record
// the largest single allocation, so the corruption tests can show that no
// count or size a file claims makes the reader allocate more than the file.
// In its own translation unit so no caller sees new and free paired inline.
#include <atomic>
#include <cstdlib>
#include <new>

#include "allocation_probe.hpp"

namespace {
std::atomic<size_t> largest{0};
}

// Every unaligned form is replaced, so that each allocation and its release
// go through the same malloc/free pair (the aligned forms keep the library's).
static void* allocate(size_t n) noexcept {
    size_t seen = largest.load();
    while (n > seen && !largest.compare_exchange_weak(seen, n)) {
    }
    return std::malloc(n ? n : 1);
}
void* operator new(size_t n) {
    if (void* p = allocate(n)) return p;
    throw std::bad_alloc();
}
void* operator new[](size_t n) {
    if (void* p = allocate(n)) return p;
    throw std::bad_alloc();
}
void* operator new(size_t n, const std::nothrow_t&) noexcept {
    return allocate(n);
}
void* operator new[](size_t n, const std::nothrow_t&) noexcept {
    return allocate(n);
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete[](void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, size_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, size_t) noexcept {
    std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
    std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
    std::free(p);
}

namespace shapes::shobj::test {
void reset_largest_allocation() {
    largest = 0;
}
size_t largest_allocation() {
    return largest.load();
}
} // namespace shapes::shobj::test
