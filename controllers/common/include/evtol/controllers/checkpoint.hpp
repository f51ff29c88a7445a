#pragma once
// Controller checkpoints (the ABI's save_state/restore_state): a versioned, size-checked and
// checksummed byte buffer. Layout (host byte order — a checkpoint is for the same build and
// machine, e.g. a restart or a branch of a run, not an exchange format):
//   "EVCK" | u32 format version | u32 name length | name | u64 payload size | payload |
//   u64 FNV-1a checksum of the payload
// Doubles are copied bit for bit, so a restored controller produces bitwise identical outputs.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace evtol::controllers {

/// FNV-1a, 64 bit (Fowler–Noll–Vo; http://www.isthe.com/chongo/tech/comp/fnv/).
inline std::uint64_t fnv1a64(const std::uint8_t* data, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// Appends fields to a payload.
class StateWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&v, sizeof(T));
  }
  void put_bool(bool b) { put<std::uint8_t>(b ? 1 : 0); }
  template <class Vec3>
  void put_vec3(const Vec3& v) {
    for (int i = 0; i < 3; ++i) put<double>(v[i]);
  }
  void append(const void* data, std::size_t n) {
    const std::size_t at = bytes_.size();
    bytes_.resize(at + n);
    std::memcpy(bytes_.data() + at, data, n);
  }
  [[nodiscard]] const std::vector<std::uint8_t>& payload() const { return bytes_; }

  /// The framed checkpoint of `owner` (a plugin name) at `version`.
  [[nodiscard]] std::vector<std::uint8_t> finish(const std::string& owner,
                                                 std::uint32_t version) const {
    StateWriter out;
    out.append("EVCK", 4);
    out.put<std::uint32_t>(version);
    out.put<std::uint32_t>(static_cast<std::uint32_t>(owner.size()));
    out.append(owner.data(), owner.size());
    out.put<std::uint64_t>(bytes_.size());
    out.append(bytes_.data(), bytes_.size());
    out.put<std::uint64_t>(fnv1a64(bytes_.data(), bytes_.size()));
    return out.bytes_;
  }

 private:
  std::vector<std::uint8_t> bytes_;
};

/// Reads a framed checkpoint; every failure throws std::runtime_error naming what is wrong.
class StateReader {
 public:
  /// Checks magic, owner, version, declared size against the buffer size, and the checksum.
  StateReader(const std::vector<std::uint8_t>& buf, const std::string& owner, std::uint32_t version)
      : owner_(owner) {
    const std::string what = owner + " checkpoint: ";
    const std::size_t head = 4 + 4 + 4;
    if (buf.size() < head + 8 + 8)
      throw std::runtime_error(what + "buffer of " + std::to_string(buf.size()) +
                               " bytes is too short to be a checkpoint");
    if (std::memcmp(buf.data(), "EVCK", 4) != 0)
      throw std::runtime_error(what + "not a controller checkpoint (bad magic)");
    std::uint32_t v = 0, name_len = 0;
    std::memcpy(&v, buf.data() + 4, 4);
    std::memcpy(&name_len, buf.data() + 8, 4);
    if (buf.size() < head + name_len + 16)
      throw std::runtime_error(what + "truncated header (" + std::to_string(buf.size()) +
                               " bytes)");
    const std::string name(reinterpret_cast<const char*>(buf.data() + head), name_len);
    if (name != owner)
      throw std::runtime_error(what + "the buffer is a checkpoint of '" + name + "', not of '" +
                               owner + "'");
    if (v != version)
      throw std::runtime_error(what + "format version " + std::to_string(v) +
                               " is not supported (expected " + std::to_string(version) + ")");
    std::uint64_t size = 0;
    std::memcpy(&size, buf.data() + head + name_len, 8);
    const std::size_t start = head + name_len + 8;
    if (buf.size() != start + size + 8)
      throw std::runtime_error(what + "wrong size: the header declares a " + std::to_string(size) +
                               "-byte payload, so " + std::to_string(start + size + 8) +
                               " bytes in all, but the buffer has " + std::to_string(buf.size()));
    payload_.assign(buf.begin() + static_cast<std::ptrdiff_t>(start),
                    buf.begin() + static_cast<std::ptrdiff_t>(start + size));
    std::uint64_t sum = 0;
    std::memcpy(&sum, buf.data() + start + size, 8);
    if (sum != fnv1a64(payload_.data(), payload_.size()))
      throw std::runtime_error(what + "checksum mismatch (the buffer is corrupt)");
  }

  template <class T>
  T get(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (pos_ + sizeof(T) > payload_.size())
      throw std::runtime_error(owner_ + " checkpoint: payload ends before field '" + field + "'");
    T v;
    std::memcpy(&v, payload_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  bool get_bool(const char* field) {
    const auto b = get<std::uint8_t>(field);
    if (b > 1)
      throw std::runtime_error(owner_ + " checkpoint: field '" + field + "' is not a boolean");
    return b == 1;
  }
  template <class Vec3>
  void get_vec3(Vec3& v, const char* field) {
    for (int i = 0; i < 3; ++i) v[i] = get<double>(field);
  }
  /// Fails unless the payload was read to its end (a layout mismatch).
  void finish() const {
    if (pos_ != payload_.size())
      throw std::runtime_error(owner_ + " checkpoint: " + std::to_string(payload_.size() - pos_) +
                               " unread payload bytes (layout mismatch)");
  }
  /// For values that must satisfy an invariant after reading.
  void require(bool ok, const std::string& message) const {
    if (!ok) throw std::runtime_error(owner_ + " checkpoint: " + message);
  }

 private:
  std::string owner_;
  std::vector<std::uint8_t> payload_;
  std::size_t pos_ = 0;
};

}  // namespace evtol::controllers
