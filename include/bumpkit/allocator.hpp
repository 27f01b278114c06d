// bumpkit: the allocator behind image storage.
//
// Two properties matter for multi-megapixel images:
// - Elements are default-initialized, not zeroed: a buffer's pages are first
//   touched by the kernel that fills it (in parallel), not by a serial memset.
// - Blocks of 4 MiB or more are 2 MiB aligned and advised as transparent huge
//   pages (Linux madvise), which cuts page faults 512-fold; on virtual
//   machines a 4 KiB fault can cost microseconds.
#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>

namespace bumpkit {

namespace detail {
void* allocate_large(std::size_t bytes);
void deallocate_large(void* p, std::size_t bytes) noexcept;
}  // namespace detail

template <class T>
struct ImageAllocator {
    using value_type = T;

    ImageAllocator() = default;
    template <class U>
    ImageAllocator(const ImageAllocator<U>&) noexcept {}  // NOLINT: rebind

    T* allocate(std::size_t n) { return static_cast<T*>(detail::allocate_large(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) noexcept { detail::deallocate_large(p, n * sizeof(T)); }

    /// Value-initialization becomes default-initialization (no zeroing).
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }

    template <class U>
    bool operator==(const ImageAllocator<U>&) const noexcept {
        return true;
    }
};

}  // namespace bumpkit
