#pragma once
// One 64-byte-aligned, zero-initialised buffer of trivially copyable values.
// The particle store keeps one per field; capacity is set by the store (padded to
// the SIMD batch), so this class does no growth policy of its own.
#include <cstddef>
#include <cstring>
#include <new>
#include <span>
#include <type_traits>
#include <utility>

namespace sphswe {

inline constexpr std::size_t buffer_alignment = 64;  ///< one cache line, one AVX-512 register

template <class T>
class AlignedBuffer {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t count) { reset(count); }
  AlignedBuffer(const AlignedBuffer& other) : AlignedBuffer(other.count_) {
    if (count_ != 0) std::memcpy(data_, other.data_, count_ * sizeof(T));
  }
  AlignedBuffer(AlignedBuffer&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)), count_(std::exchange(other.count_, 0)) {}
  AlignedBuffer& operator=(AlignedBuffer other) noexcept {
    std::swap(data_, other.data_);
    std::swap(count_, other.count_);
    return *this;
  }
  ~AlignedBuffer() { release(); }

  /// Discards the contents and allocates `count` zeroed elements.
  void reset(std::size_t count) {
    release();
    if (count == 0) return;
    data_ = static_cast<T*>(::operator new[](count * sizeof(T), std::align_val_t{buffer_alignment}));
    std::memset(static_cast<void*>(data_), 0, count * sizeof(T));
    count_ = count;
  }

  T* data() noexcept { return data_; }
  const T* data() const noexcept { return data_; }
  std::size_t size() const noexcept { return count_; }
  T& operator[](std::size_t i) noexcept { return data_[i]; }
  const T& operator[](std::size_t i) const noexcept { return data_[i]; }
  std::span<T> span() noexcept { return {data_, count_}; }
  std::span<const T> span() const noexcept { return {data_, count_}; }

 private:
  void release() noexcept {
    if (data_ != nullptr) ::operator delete[](static_cast<void*>(data_), std::align_val_t{buffer_alignment});
    data_ = nullptr;
    count_ = 0;
  }
  T* data_ = nullptr;
  std::size_t count_ = 0;
};

}  // namespace sphswe
