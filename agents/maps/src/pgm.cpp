// PGM parser: every malformed input ends in a LoadError naming the file and
// the problem; no input can make it read out of bounds or allocate unbounded.
#include "marca/maps/pgm.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>

namespace marca::maps {
namespace {

bool is_space(std::uint8_t c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
bool is_digit(std::uint8_t c) { return c >= '0' && c <= '9'; }

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> b) : b_(b) {}

  // Skips whitespace and '#' comments (which run to the end of the line).
  void skip_space_and_comments() {
    while (pos_ < b_.size()) {
      if (is_space(b_[pos_])) {
        ++pos_;
      } else if (b_[pos_] == '#') {
        while (pos_ < b_.size() && b_[pos_] != '\n' && b_[pos_] != '\r') ++pos_;
      } else {
        break;
      }
    }
  }

  enum class Num { kOk, kEnd, kNotANumber, kTooBig };

  Num read_uint(std::uint32_t limit, std::uint32_t& out) {
    skip_space_and_comments();
    if (pos_ >= b_.size()) return Num::kEnd;
    if (!is_digit(b_[pos_])) return Num::kNotANumber;
    std::uint64_t v = 0;
    while (pos_ < b_.size() && is_digit(b_[pos_])) {
      v = v * 10u + static_cast<std::uint64_t>(b_[pos_] - '0');
      if (v > limit) return Num::kTooBig;
      ++pos_;
    }
    // A number must end at whitespace, a comment or the end of the data.
    if (pos_ < b_.size() && !is_space(b_[pos_]) && b_[pos_] != '#') return Num::kNotANumber;
    out = static_cast<std::uint32_t>(v);
    return Num::kOk;
  }

  [[nodiscard]] std::size_t pos() const { return pos_; }
  void set_pos(std::size_t p) { pos_ = p; }
  [[nodiscard]] std::size_t size() const { return b_.size(); }
  [[nodiscard]] std::uint8_t at(std::size_t i) const { return b_[i]; }

 private:
  std::span<const std::uint8_t> b_;
  std::size_t pos_{0};
};

LoadError err(const std::string& name, std::string what) { return LoadError{name, 0, std::move(what)}; }

std::string printable_magic(std::span<const std::uint8_t> b) {
  std::string s;
  for (std::size_t i = 0; i < b.size() && i < 2; ++i) {
    const auto c = b[i];
    if (c >= 0x20 && c < 0x7f) {
      s += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned>(c));
      s += hex;
    }
  }
  return s;
}

}  // namespace

Result<PgmImage> parse_pgm(std::span<const std::uint8_t> bytes, const std::string& name) {
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2')) {
    return err(name, "bad magic '" + printable_magic(bytes) + "' (expected P5 binary or P2 ASCII PGM)");
  }
  const bool binary = bytes[1] == '5';
  Reader r(bytes);
  r.set_pos(2);
  if (r.size() > 2 && !is_space(r.at(2)) && r.at(2) != '#') {
    return err(name, "bad magic: 'P" + std::string(1, static_cast<char>(bytes[1])) + "' must be followed by whitespace");
  }

  std::uint32_t w = 0;
  std::uint32_t h = 0;
  std::uint32_t maxval = 0;
  const char* field_names[3] = {"width", "height", "maxval"};
  std::uint32_t* fields[3] = {&w, &h, &maxval};
  const std::uint32_t limits[3] = {1u << 20, 1u << 20, 65535u};
  for (int i = 0; i < 3; ++i) {
    switch (r.read_uint(limits[i], *fields[i])) {
      case Reader::Num::kOk:
        break;
      case Reader::Num::kEnd:
        return err(name, std::string("truncated header: missing ") + field_names[i]);
      case Reader::Num::kNotANumber:
        return err(name, std::string("bad header: ") + field_names[i] + " is not a decimal number");
      case Reader::Num::kTooBig:
        if (i == 2) return err(name, "bad maxval: must be 1..65535");
        return err(name, std::string("bad header: ") + field_names[i] + " is too large");
    }
  }
  if (w == 0 || h == 0) return err(name, "bad header: width and height must be at least 1");
  if (maxval == 0) return err(name, "bad maxval 0: must be 1..65535");
  const std::size_t pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (pixels > kPgmMaxPixels) {
    return err(name, "image too large: " + std::to_string(w) + "x" + std::to_string(h) + " exceeds " +
                         std::to_string(kPgmMaxPixels) + " pixels");
  }

  PgmImage img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.maxval = static_cast<std::uint16_t>(maxval);
  img.samples.resize(pixels);

  if (binary) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (r.pos() >= r.size()) return err(name, "truncated raster: no data after the header");
    r.set_pos(r.pos() + 1);
    const std::size_t bps = maxval > 255 ? 2 : 1;
    const std::size_t need = pixels * bps;
    const std::size_t have = r.size() - r.pos();
    if (have < need) {
      return err(name, "truncated raster: expected " + std::to_string(need) + " bytes for " + std::to_string(w) + "x" +
                           std::to_string(h) + (bps == 2 ? " 16-bit" : " 8-bit") + " samples, got " +
                           std::to_string(have));
    }
    std::size_t p = r.pos();
    for (std::size_t i = 0; i < pixels; ++i) {
      std::uint32_t v = r.at(p++);
      if (bps == 2) v = (v << 8) | r.at(p++);
      if (v > maxval) {
        return err(name, "bad sample " + std::to_string(v) + " > maxval " + std::to_string(maxval) + " at pixel " +
                             std::to_string(i % w) + "," + std::to_string(i / w));
      }
      img.samples[i] = static_cast<std::uint16_t>(v);
    }
    // Trailing whitespace is tolerated (some writers add a newline); anything
    // else means the header's size does not describe the file.
    for (std::size_t i = p; i < r.size(); ++i) {
      if (!is_space(r.at(i))) {
        return err(name, "size mismatch: " + std::to_string(r.size() - p) + " bytes after the " + std::to_string(w) +
                             "x" + std::to_string(h) + " raster");
      }
    }
  } else {
    for (std::size_t i = 0; i < pixels; ++i) {
      std::uint32_t v = 0;
      switch (r.read_uint(65535u, v)) {
        case Reader::Num::kOk:
          break;
        case Reader::Num::kEnd:
          return err(name, "truncated raster: expected " + std::to_string(pixels) + " samples, got " +
                               std::to_string(i));
        case Reader::Num::kNotANumber:
        case Reader::Num::kTooBig:
          return err(name, "bad sample at pixel " + std::to_string(i % w) + "," + std::to_string(i / w) +
                               ": not a number in 0..65535");
      }
      if (v > maxval) {
        return err(name, "bad sample " + std::to_string(v) + " > maxval " + std::to_string(maxval) + " at pixel " +
                             std::to_string(i % w) + "," + std::to_string(i / w));
      }
      img.samples[i] = static_cast<std::uint16_t>(v);
    }
    r.skip_space_and_comments();
    if (r.pos() < r.size()) {
      return err(name, "size mismatch: more samples than " + std::to_string(w) + "x" + std::to_string(h));
    }
  }
  return img;
}

Result<PgmImage> load_pgm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return err(path, "cannot open image file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return err(path, "read error");
  return parse_pgm(bytes, path);
}

bool write_pgm(const std::string& path, const PgmImage& image) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return false;
  out << "P5\n" << image.width << ' ' << image.height << '\n' << image.maxval << '\n';
  for (const auto s : image.samples) {
    if (image.maxval > 255) out.put(static_cast<char>(s >> 8));
    out.put(static_cast<char>(s & 0xffu));
  }
  return static_cast<bool>(out);
}

}  // namespace marca::maps
