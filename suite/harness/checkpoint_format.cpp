#include "checkpoint_format.hpp"

#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include <fmt/format.h>

#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/read_file.hpp>

namespace shearbench {
namespace {

// The file: 7 bytes "SHBCKPT", one byte of format version ('1' had neither
// checksum nor kernel continuation, '2' no checksum), the payload (the kernel
// continuation after the contacts), and the 64-bit FNV-1a hash of everything before it.
// Any change of one byte changes the hash (each FNV-1a step is a bijection of
// the running state), and other damage goes unnoticed with probability 2^-64.
constexpr char kMagic[7] = {'S', 'H', 'B', 'C', 'K', 'P', 'T'};
constexpr char kVersion = '3';
constexpr std::size_t kHeaderSize = sizeof kMagic + 1;
constexpr std::size_t kChecksumSize = sizeof(std::uint64_t);

std::uint64_t fnv1a_64(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char byte : bytes) {
    hash ^= static_cast<unsigned char>(byte);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

class Writer {
 public:
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void put(const T& value) { bytes_.append(reinterpret_cast<const char*>(&value), sizeof value); }
  void put(const std::string& text) {
    put(static_cast<std::uint64_t>(text.size()));
    bytes_ += text;
  }
  void put(const Mat3& m) {
    for (int k = 0; k < 9; ++k) put(m.data()[k]);
  }
  void put(const Vec3& v) {
    for (int k = 0; k < 3; ++k) put(v[k]);
  }
  template <class T>
  void put(const std::vector<T>& values) {
    put(static_cast<std::uint64_t>(values.size()));
    for (const T& value : values) put(value);
  }
  [[nodiscard]] const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(std::string bytes, std::string name) : bytes_(std::move(bytes)), name_(std::move(name)) {}

  template <class T>
  requires std::is_trivially_copyable_v<T>
  void get(T& value) {
    need(sizeof value);
    std::memcpy(&value, bytes_.data() + at_, sizeof value);
    at_ += sizeof value;
  }
  void get(std::string& text) {
    const std::uint64_t size = count(1);
    text.assign(bytes_.data() + at_, size);
    at_ += size;
  }
  void get(Mat3& m) {
    for (int k = 0; k < 9; ++k) get(m.data()[k]);
  }
  void get(Vec3& v) {
    for (int k = 0; k < 3; ++k) get(v[k]);
  }
  template <class T>
  void get(std::vector<T>& values) {
    values.resize(count(sizeof(T) > 8 ? 8 : sizeof(T)));
    for (T& value : values) get(value);
  }
  void expect_end() const {
    if (at_ != bytes_.size()) fail("has trailing data");
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::invalid_argument(fmt::format("checkpoint {} {}: it cannot be resumed", name_, why));
  }

 private:
  // A length prefix, checked against what is left so that a corrupt file cannot
  // ask for a huge allocation.
  std::uint64_t count(std::size_t min_element_size) {
    std::uint64_t n = 0;
    get(n);
    if (n > (bytes_.size() - at_) / min_element_size) fail("is truncated or corrupt");
    return n;
  }
  void need(std::size_t n) const {
    if (bytes_.size() - at_ < n) fail("is truncated");
  }
  std::string bytes_;
  std::string name_;
  std::size_t at_ = 0;
};

void put_sample(Writer& w, const StressSample& s) {
  w.put(s.step);
  w.put(s.time);
  w.put(s.strain);
  w.put(s.collisional);
  w.put(s.streaming);
  w.put(s.contacts_per_particle);
}

// Refuses a file that is not a checkpoint, is of another format version, or
// whose bytes are not those written (a flipped bit, a truncation).
void check_integrity(const std::string& bytes, const std::string& name) {
  const auto refuse = [&](const std::string& why) {
    throw std::invalid_argument(fmt::format("checkpoint {} {}: it cannot be resumed", name, why));
  };
  if (bytes.size() < kHeaderSize || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    refuse("is not a shearbench checkpoint");
  }
  if (const char version = bytes[sizeof kMagic]; version != kVersion) {
    const auto code = static_cast<unsigned char>(version);
    refuse(fmt::format("has format version {}, this build reads version {} only; delete it to start the run afresh",
                       std::isprint(code) ? std::string(1, version) : fmt::format("byte 0x{:02x}", code), kVersion));
  }
  if (bytes.size() < kHeaderSize + kChecksumSize) refuse("is truncated (no checksum)");
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - kChecksumSize, kChecksumSize);
  const std::uint64_t computed = fnv1a_64(std::string_view(bytes).substr(0, bytes.size() - kChecksumSize));
  if (stored != computed) {
    refuse(fmt::format("is damaged or truncated: its checksum {:016x} does not match its contents ({:016x}, {} bytes)",
                       stored, computed, bytes.size()));
  }
}

}  // namespace

void write_checkpoint(const std::filesystem::path& path, const ShearCheckpoint& c) {
  Writer w;
  for (const char byte : kMagic) w.put(byte);
  w.put(kVersion);
  w.put(c.scene);
  w.put(c.state.step);
  w.put(c.state.position);
  w.put(c.state.velocity);
  w.put(static_cast<std::uint64_t>(c.state.contacts.size()));
  for (const ContactRecord& contact : c.state.contacts) {
    w.put(contact.i);
    w.put(contact.j);
    w.put(contact.force);
  }
  // What the kernel needs to continue bit for bit (system_state.hpp).
  const KernelContinuation& k = c.state.continuation;
  w.put(k.kernel);
  w.put(k.build_step);
  w.put(k.id);
  w.put(k.position);
  w.put(k.velocity);
  w.put(k.force);
  w.put(k.build_position);
  w.put(k.build_height);
  w.put(k.nonaffine_displacement);
  const ShearProgress& p = c.progress;
  w.put(p.step);
  w.put(static_cast<std::uint64_t>(p.samples.size()));
  for (const StressSample& s : p.samples) put_sample(w, s);
  w.put(p.sum_collisional);
  w.put(p.sum_streaming);
  w.put(p.sum_contacts_per_particle);
  w.put(p.averaged_samples);
  w.put(p.profile_velocity_sum);
  w.put(p.profile_count);
  w.put(p.rebuilds);
  w.put(p.contact_updates);
  w.put(p.wall_seconds);
  w.put(p.timed_steps);
  w.put(p.profile_mean_sum);
  w.put(p.profile_mean_square_sum);
  w.put(p.profile_mean_samples);
  w.put(static_cast<std::uint64_t>(p.segments.size()));
  for (const RunSegment& segment : p.segments) {
    w.put(segment.kernel);
    w.put(segment.threads);
    w.put(segment.first_step);
    w.put(segment.last_step);
  }
  w.put(fnv1a_64(w.bytes()));
  write_file_atomically(path, w.bytes());
}

ShearCheckpoint read_checkpoint(const std::filesystem::path& path) {
  // A folder opens as a stream on Linux and fails only on the first read, with
  // libstdc++'s bare "basic_filebuf::underflow": name the file instead.
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::invalid_argument(
        fmt::format("checkpoint {} is not a regular file: give the path of a checkpoint file", path.string()));
  }
  std::string bytes = read_file_whole(path, "checkpoint");
  check_integrity(bytes, path.string());
  bytes.resize(bytes.size() - kChecksumSize);
  Reader r(std::move(bytes), path.string());
  char header[kHeaderSize];
  for (char& byte : header) r.get(byte);
  ShearCheckpoint c;
  r.get(c.scene);
  r.get(c.state.step);
  r.get(c.state.position);
  r.get(c.state.velocity);
  std::uint64_t contacts = 0;
  r.get(contacts);
  if (contacts > c.state.position.size() * 64) r.fail("is corrupt (contact count)");
  c.state.contacts.resize(contacts);
  for (ContactRecord& contact : c.state.contacts) {
    r.get(contact.i);
    r.get(contact.j);
    r.get(contact.force);
  }
  KernelContinuation& k = c.state.continuation;
  r.get(k.kernel);
  r.get(k.build_step);
  r.get(k.id);
  r.get(k.position);
  r.get(k.velocity);
  r.get(k.force);
  r.get(k.build_position);
  r.get(k.build_height);
  r.get(k.nonaffine_displacement);
  ShearProgress& p = c.progress;
  r.get(p.step);
  std::uint64_t samples = 0;
  r.get(samples);
  if (samples > p.step) r.fail("is corrupt (sample count)");
  p.samples.resize(samples);
  for (StressSample& s : p.samples) {
    r.get(s.step);
    r.get(s.time);
    r.get(s.strain);
    r.get(s.collisional);
    r.get(s.streaming);
    r.get(s.contacts_per_particle);
  }
  r.get(p.sum_collisional);
  r.get(p.sum_streaming);
  r.get(p.sum_contacts_per_particle);
  r.get(p.averaged_samples);
  r.get(p.profile_velocity_sum);
  r.get(p.profile_count);
  r.get(p.rebuilds);
  r.get(p.contact_updates);
  r.get(p.wall_seconds);
  r.get(p.timed_steps);
  r.get(p.profile_mean_sum);
  r.get(p.profile_mean_square_sum);
  r.get(p.profile_mean_samples);
  std::uint64_t segments = 0;
  r.get(segments);
  if (segments > p.step + 1) r.fail("is corrupt (segment count)");
  p.segments.resize(segments);
  for (RunSegment& segment : p.segments) {
    r.get(segment.kernel);
    r.get(segment.threads);
    r.get(segment.first_step);
    r.get(segment.last_step);
  }
  r.expect_end();
  if (c.state.velocity.size() != c.state.position.size() || p.step != c.state.step) r.fail("is inconsistent");
  return c;
}

}  // namespace shearbench
