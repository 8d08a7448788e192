#pragma once
// CRC-32 as MCAP uses it (the zlib / ISO-HDLC CRC: polynomial 0x04C11DB7 reflected, initial
// value and final xor 0xFFFFFFFF), incrementally.

#include <cstddef>
#include <cstdint>

namespace pkm::mcap {

class Crc32 {
 public:
  void update(const void* data, std::size_t n);
  std::uint32_t value() const { return ~state_; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

std::uint32_t crc32(const void* data, std::size_t n);

}  // namespace pkm::mcap
