// Fixed-width fields (host byte order: little-endian here) read front to back from a fuzzer's
// input, and written by make_corpus.cpp to build seeds in the same layout. Reading past the end
// yields zeros and sets exhausted(), so every input, however short, decodes to something.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

namespace edgestamp::fuzz {

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  template <typename T>
  T read() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value{};
    if (size_ - offset_ < sizeof(T)) {
      offset_ = size_;
      exhausted_ = true;
      return value;
    }
    std::memcpy(&value, data_ + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }

  bool exhausted() const { return exhausted_ || offset_ == size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t offset_ = 0;
  bool exhausted_ = false;
};

class ByteWriter {
 public:
  template <typename T>
  void write(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    data_.append(bytes, sizeof(T));
  }

  const std::string& data() const { return data_; }

 private:
  std::string data_;
};

}  // namespace edgestamp::fuzz
