// SHA-256 (FIPS 180-4), for the checkpoint's content checksum (checkpoint.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace vdw::io {

class Sha256 {
public:
  Sha256();
  void update(const void *data, std::size_t size);
  void update(std::string_view s) { update(s.data(), s.size()); }
  // The digest as 64 lowercase hex digits; the object is spent afterwards.
  std::string hex_digest();

private:
  void block(const std::uint8_t *p);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buf_{};
  std::size_t used_ = 0;
  std::uint64_t bytes_ = 0;
};

} // namespace vdw::io
