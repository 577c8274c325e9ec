// Crash-safe persistence of a learner's table(s): two alternating copies
// <path>.a / <path>.b, each written as tmp + fsync + rename + fsync(dir), so a
// crash at any instant leaves at least the older copy whole; load() takes the
// newest copy that passes every check. Off the real-time path (allocates).
#include "marca/agents/learning/persistence.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "marca/agents/learning/learner.hpp"

namespace marca::agents::learning {

namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() noexcept {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

// A file larger than the biggest table cannot be ours; it is not read whole.
constexpr std::size_t kMaxFileBytes = learner_file_bytes(kMaxStates, kMaxActions, 2);

std::string errno_text(int e) {
  return std::string(std::strerror(e));
}

// Fixed-buffer writer that keeps the running CRC; the first error sticks.
class Writer {
 public:
  explicit Writer(int fd) noexcept : fd_(fd) {}
  void u32(std::uint32_t v) noexcept {
    for (int k = 0; k < 4; ++k) byte(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void u64(std::uint64_t v) noexcept {
    for (int k = 0; k < 8; ++k) byte(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void f64(double v) noexcept { u64(std::bit_cast<std::uint64_t>(v)); }
  void raw(const std::uint8_t* p, std::size_t n) noexcept {
    for (std::size_t k = 0; k < n; ++k) byte(p[k]);
  }
  void byte(std::uint8_t b) noexcept {
    buf_[n_++] = b;
    if (n_ == buf_.size()) flush();
  }
  [[nodiscard]] std::uint32_t crc() const noexcept { return crc32(buf_.data(), n_, crc_); }
  // Writes what is buffered; returns 0 or the errno of the first failure.
  int flush() noexcept {
    if (err_ == 0 && n_ > 0) {
      crc_ = crc32(buf_.data(), n_, crc_);
      std::size_t off = 0;
      while (off < n_) {
        const ssize_t w = ::write(fd_, buf_.data() + off, n_ - off);
        if (w < 0) {
          if (errno == EINTR) continue;
          err_ = errno;
          break;
        }
        off += static_cast<std::size_t>(w);
      }
    }
    n_ = 0;
    return err_;
  }

 private:
  int fd_;
  std::array<std::uint8_t, 1024> buf_{};
  std::size_t n_{0};
  std::uint32_t crc_{0};
  int err_{0};
};

std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

struct Copy {
  bool valid{false};
  std::string file;
  std::string reason;  // why it is not valid
  std::uint64_t seq{0};
  std::vector<std::uint8_t> bytes;
};

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

// Reads and checks one copy against what this learner holds.
Copy inspect(const std::string& file, Algorithm algorithm, std::size_t states, std::size_t actions,
             std::size_t tables) {
  Copy c;
  c.file = file;
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    c.reason = e == ENOENT ? std::string("missing") : "cannot open: " + errno_text(e);
    return c;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size < 0) {
    c.reason = "cannot stat: " + errno_text(errno);
    ::close(fd);
    return c;
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > kMaxFileBytes) {
    c.reason = std::to_string(size) + " bytes, more than any learner file (" +
               std::to_string(kMaxFileBytes) + ")";
    ::close(fd);
    return c;
  }
  c.bytes.resize(size);
  std::size_t off = 0;
  while (off < size) {
    const ssize_t r = ::read(fd, c.bytes.data() + off, size - off);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    off += static_cast<std::size_t>(r);
  }
  const int read_errno = errno;
  ::close(fd);
  if (off != size) {
    c.reason = "read failed after " + std::to_string(off) + " of " + std::to_string(size) +
               " bytes: " + errno_text(read_errno);
    return c;
  }
  const FileCheck chk = check_learner_file(c.bytes, algorithm, states, actions, tables);
  c.valid = chk.valid;
  c.seq = chk.seq;
  c.reason = chk.reason;
  return c;
}

std::string directory_of(const std::string& file) {
  const std::size_t slash = file.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return file.substr(0, slash);
}

std::string describe(const Copy& c) {
  return c.file + ": " + (c.valid ? "seq " + std::to_string(c.seq) : c.reason);
}

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc) noexcept {
  crc = ~crc;
  for (std::size_t k = 0; k < n; ++k) crc = kCrcTable[(crc ^ data[k]) & 0xFFU] ^ (crc >> 8);
  return ~crc;
}

FileCheck check_learner_file(std::span<const std::uint8_t> bytes, Algorithm algorithm,
                             std::size_t states, std::size_t actions, std::size_t tables) {
  FileCheck c;
  const std::size_t size = bytes.size();
  const std::uint8_t* p = bytes.data();
  if (size < kFileHeaderBytes + 4U) {
    c.reason = "truncated: " + std::to_string(size) + " bytes, the header alone needs " +
               std::to_string(kFileHeaderBytes + 4U);
    return c;
  }
  if (std::memcmp(p, kFileMagic.data(), kFileMagic.size()) != 0) {
    c.reason = "bad magic (not a learner table file)";
    return c;
  }
  const std::uint32_t version = get_u32(p + 8);
  if (version != kFileVersion) {
    c.reason = "format version " + std::to_string(version) + ", this build reads " +
               std::to_string(kFileVersion);
    return c;
  }
  const std::uint32_t f_alg = get_u32(p + 12);
  const std::uint32_t f_states = get_u32(p + 16);
  const std::uint32_t f_actions = get_u32(p + 20);
  const std::uint32_t f_tables = get_u32(p + 24);
  if (f_states > kMaxStates || f_actions > kMaxActions || f_tables > 2 ||
      size != learner_file_bytes(f_states, f_actions, f_tables)) {
    c.reason = std::to_string(size) + " bytes, but the header declares " +
               std::to_string(f_states) + " states x " + std::to_string(f_actions) + " actions x " +
               std::to_string(f_tables) + " tables (truncated, extended or a corrupt header)";
    return c;
  }
  const std::uint32_t stored = get_u32(p + size - 4U);
  const std::uint32_t computed = crc32(p, size - 4U);
  if (stored != computed) {
    c.reason = "CRC mismatch: stored " + hex32(stored) + ", computed " + hex32(computed);
    return c;
  }
  if (f_alg != static_cast<std::uint32_t>(algorithm)) {
    Algorithm fa = static_cast<Algorithm>(f_alg);
    const std::string_view name =
        f_alg >= 1 && f_alg <= 4 ? to_string(fa) : std::string_view{"unknown"};
    c.reason = "written by " + std::string(name) + " (id " + std::to_string(f_alg) +
               "), this learner is " + std::string(to_string(algorithm));
    return c;
  }
  if (f_states != states || f_actions != actions || f_tables != tables) {
    c.reason = "holds " + std::to_string(f_states) + " states x " + std::to_string(f_actions) +
               " actions x " + std::to_string(f_tables) + " tables, this learner has " +
               std::to_string(states) + " x " + std::to_string(actions) + " x " +
               std::to_string(tables);
    return c;
  }
  const double eps = std::bit_cast<double>(get_u64(p + 48));
  if (!std::isfinite(eps) || eps < 0.0 || eps > 1.0) {
    c.reason = "epsilon out of [0, 1]";
    return c;
  }
  const std::uint8_t* q = p + kFileHeaderBytes;
  for (std::size_t t = 0; t < tables; ++t) {
    for (std::size_t s = 0; s < states; ++s) {
      for (std::size_t a = 0; a < actions; ++a, q += 8) {
        if (!std::isfinite(std::bit_cast<double>(get_u64(q)))) {
          c.reason = "non-finite Q in table " + std::to_string(t) + " at state " +
                     std::to_string(s) + " action " + std::to_string(a);
          return c;
        }
      }
    }
  }
  c.seq = get_u64(p + 32);
  c.valid = true;
  return c;
}

bool TabularLearner::copy_persisted_from(const TabularLearner& other) noexcept {
  if (other.algorithm_ != algorithm_ || other.table_count_ != table_count_ || other.space_.size() != space_.size() ||
      other.actions_.count != actions_.count) {
    return false;
  }
  tables_ = other.tables_;
  epsilon_ = other.epsilon_;
  seq_ = other.seq_;
  counters_.decisions = other.counters_.decisions;
  return true;
}

PersistResult TabularLearner::save(std::string_view path) {
  PersistResult r;
  const std::string base(path);
  const Copy a = inspect(base + ".a", algorithm_, space_.size(), actions_.count, table_count_);
  const Copy b = inspect(base + ".b", algorithm_, space_.size(), actions_.count, table_count_);
  // Replace the copy that is not the newest valid one; a crash while writing
  // then leaves the newest one alone.
  const bool b_newest = b.valid && (!a.valid || b.seq > a.seq);
  const Copy& keep = b_newest ? b : a;
  r.file = b_newest ? a.file : b.file;
  if (!a.valid && !b.valid) r.file = a.file;
  std::uint64_t seq = seq_;
  if (a.valid && a.seq > seq) seq = a.seq;
  if (b.valid && b.seq > seq) seq = b.seq;
  ++seq;

  const std::string tmp = r.file + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    r.message = tmp + ": cannot create: " + errno_text(errno);
    return r;
  }
  Writer w(fd);
  w.raw(kFileMagic.data(), kFileMagic.size());
  w.u32(kFileVersion);
  w.u32(static_cast<std::uint32_t>(algorithm_));
  w.u32(static_cast<std::uint32_t>(space_.size()));
  w.u32(static_cast<std::uint32_t>(actions_.count));
  w.u32(static_cast<std::uint32_t>(table_count_));
  w.u32(0);  // reserved
  w.u64(seq);
  w.u64(counters_.decisions);
  w.f64(epsilon_);
  for (std::size_t t = 0; t < table_count_; ++t) {
    for (std::size_t s = 0; s < space_.size(); ++s) {
      for (std::size_t k = 0; k < actions_.count; ++k) w.f64(tables_[t].q(s, k));
    }
  }
  for (std::size_t t = 0; t < table_count_; ++t) {
    for (std::size_t s = 0; s < space_.size(); ++s) {
      for (std::size_t k = 0; k < actions_.count; ++k) w.u32(tables_[t].visits(s, k));
    }
  }
  w.u32(w.crc());
  int err = w.flush();
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    r.message = tmp + ": write failed: " + errno_text(err);
    ::unlink(tmp.c_str());
    return r;
  }
  if (::rename(tmp.c_str(), r.file.c_str()) != 0) {
    r.message = tmp + ": rename to " + r.file + " failed: " + errno_text(errno);
    ::unlink(tmp.c_str());
    return r;
  }
  // The rename is only durable once the directory entry is.
  const std::string dir = directory_of(r.file);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0 || ::fsync(dfd) != 0) {
    r.message = dir + ": fsync of the directory failed: " + errno_text(errno) + " (" + r.file +
                " written, its rename may not survive a power cut)";
    if (dfd >= 0) ::close(dfd);
    seq_ = seq;
    r.seq = seq;
    return r;
  }
  ::close(dfd);
  seq_ = seq;
  r.ok = true;
  r.seq = seq;
  r.message = r.file + ": seq " + std::to_string(seq) + " written";
  if (keep.valid) r.message += " (" + keep.file + " keeps seq " + std::to_string(keep.seq) + ")";
  return r;
}

PersistResult TabularLearner::load(std::string_view path) {
  PersistResult r;
  const std::string base(path);
  const Copy a = inspect(base + ".a", algorithm_, space_.size(), actions_.count, table_count_);
  const Copy b = inspect(base + ".b", algorithm_, space_.size(), actions_.count, table_count_);
  if (!a.valid && !b.valid) {
    install_default();
    on_reset();
    counters_.decisions = 0;
    r.used_default = true;
    r.message = describe(a) + "; " + describe(b) + "; using the default table (" +
                (cfg_.prior != nullptr ? "the prior" : "zeros") + ")";
    return r;
  }
  const Copy& c = (b.valid && (!a.valid || b.seq > a.seq)) ? b : a;
  const Copy& other = &c == &a ? b : a;
  const std::uint8_t* p = c.bytes.data();
  clear_learnt();  // the spread statistics are not persisted: the prior spread again
  const std::size_t n = space_.size() * actions_.count;
  const std::uint8_t* q = p + kFileHeaderBytes;
  const std::uint8_t* v = q + table_count_ * n * 8U;
  for (std::size_t t = 0; t < table_count_; ++t) {
    for (std::size_t s = 0; s < space_.size(); ++s) {
      for (std::size_t k = 0; k < actions_.count; ++k, q += 8, v += 4) {
        tables_[t].set_q(s, k, std::bit_cast<double>(get_u64(q)));
        tables_[t].set_visits(s, k, get_u32(v));
      }
    }
  }
  on_reset();
  counters_.decisions = get_u64(p + 40);
  epsilon_ = std::bit_cast<double>(get_u64(p + 48));
  seq_ = c.seq;
  r.ok = true;
  r.seq = c.seq;
  r.file = c.file;
  r.message = "loaded " + c.file + " (seq " + std::to_string(c.seq) + "); " + describe(other);
  return r;
}

}  // namespace marca::agents::learning
