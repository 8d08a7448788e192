#pragma once
// Little-endian encoding of MCAP fields (the spec's primitive, String, Bytes, Map types).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "pkm/mcap/records.hpp"

namespace pkm::mcap::detail {

class Encoder {
 public:
  explicit Encoder(std::vector<std::uint8_t>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void raw(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void stringMap(const std::map<std::string, std::string>& m) {
    const std::size_t at = out_.size();
    u32(0);
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
    patch32(at, static_cast<std::uint32_t>(out_.size() - at - 4));
  }
  /// Starts a record: opcode and a length patched by end().
  std::size_t begin(Op op) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t at = out_.size();
    u64(0);
    return at;
  }
  void end(std::size_t at) {
    const std::uint64_t n = out_.size() - at - 8;
    for (int i = 0; i < 8; ++i) out_[at + i] = static_cast<std::uint8_t>(n >> (8 * i));
  }
  void patch32(std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::size_t size() const { return out_.size(); }

 private:
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& out_;
};

}  // namespace pkm::mcap::detail
