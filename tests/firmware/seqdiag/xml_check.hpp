// A small XML 1.0 well-formedness check for the SVG that seqdiag writes (tags
// balanced, one root, attributes quoted and unique, entities known, valid
// UTF-8 without control characters). Shared by the unit tests and the fuzzer.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace seqdiag_test {

// Empty when `doc` is well-formed; otherwise what is wrong and at which byte.
inline std::string xml_error(std::string_view doc) {
  const auto at = [](std::size_t i, const std::string& what) {
    return what + " at byte " + std::to_string(i);
  };
  // Encoding first: every later check can then work on bytes.
  for (std::size_t i = 0; i < doc.size();) {
    const auto c = static_cast<unsigned char>(doc[i]);
    if (c < 0x80) {
      if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') return at(i, "control character");
      ++i;
      continue;
    }
    std::size_t len = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
    if (len == 0 || c > 0xF4 || i + len > doc.size()) return at(i, "invalid UTF-8");
    const auto c1 = static_cast<unsigned char>(doc[i + 1]);
    if ((c == 0xE0 && c1 < 0xA0) || (c == 0xED && c1 > 0x9F) || (c == 0xF0 && c1 < 0x90) ||
        (c == 0xF4 && c1 > 0x8F)) {
      return at(i, "invalid UTF-8 (overlong or surrogate)");
    }
    for (std::size_t k = 1; k < len; ++k) {
      if ((static_cast<unsigned char>(doc[i + k]) & 0xC0) != 0x80) return at(i, "invalid UTF-8");
    }
    i += len;
  }

  const auto name_start = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':';
  };
  const auto name_char = [&](char c) {
    return name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
  };
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  // An entity reference starting at doc[i] == '&'; returns its length or 0.
  const auto entity = [&](std::size_t i) -> std::size_t {
    const std::size_t semi = doc.find(';', i);
    if (semi == std::string_view::npos || semi - i > 10) return 0;
    const std::string_view e = doc.substr(i + 1, semi - i - 1);
    if (e == "amp" || e == "lt" || e == "gt" || e == "quot" || e == "apos") return semi - i + 1;
    if (e.size() >= 2 && e[0] == '#') {
      const bool hex = e[1] == 'x';
      const std::string_view digits = e.substr(hex ? 2 : 1);
      if (digits.empty()) return 0;
      for (const char d : digits) {
        const bool ok = (d >= '0' && d <= '9') ||
                        (hex && ((d >= 'a' && d <= 'f') || (d >= 'A' && d <= 'F')));
        if (!ok) return 0;
      }
      return semi - i + 1;
    }
    return 0;
  };

  std::vector<std::string> open;
  bool root_seen = false;
  std::size_t i = 0;
  if (doc.substr(0, 5) == "<?xml") {
    const std::size_t end = doc.find("?>");
    if (end == std::string_view::npos) return at(0, "unterminated XML declaration");
    i = end + 2;
  }
  while (i < doc.size()) {
    const char c = doc[i];
    if (c != '<') {
      if (open.empty() && !space(c)) return at(i, "text outside the root element");
      if (c == '&') {
        const std::size_t n = entity(i);
        if (n == 0) return at(i, "bad entity reference");
        i += n;
        continue;
      }
      if (c == '>') {
        // Allowed by XML, but this writer always escapes it: a bare '>' means a bug.
        return at(i, "unescaped '>' in text");
      }
      ++i;
      continue;
    }
    if (doc.substr(i, 4) == "<!--") {
      const std::size_t end = doc.find("-->", i + 4);
      if (end == std::string_view::npos) return at(i, "unterminated comment");
      i = end + 3;
      continue;
    }
    const bool closing = i + 1 < doc.size() && doc[i + 1] == '/';
    std::size_t j = i + (closing ? 2 : 1);
    if (j >= doc.size() || !name_start(doc[j])) return at(i, "bad tag name");
    const std::size_t name_begin = j;
    while (j < doc.size() && name_char(doc[j])) ++j;
    const std::string name(doc.substr(name_begin, j - name_begin));
    if (closing) {
      while (j < doc.size() && space(doc[j])) ++j;
      if (j >= doc.size() || doc[j] != '>') return at(i, "bad closing tag");
      if (open.empty() || open.back() != name) return at(i, "mismatched </" + name + ">");
      open.pop_back();
      i = j + 1;
      continue;
    }
    if (open.empty() && root_seen) return at(i, "second root element");
    std::vector<std::string> attrs;
    bool self_closing = false;
    for (;;) {
      const std::size_t before = j;
      while (j < doc.size() && space(doc[j])) ++j;
      if (j >= doc.size()) return at(i, "unterminated tag");
      if (doc[j] == '>') {
        ++j;
        break;
      }
      if (doc[j] == '/') {
        if (j + 1 >= doc.size() || doc[j + 1] != '>') return at(j, "bad '/' in tag");
        self_closing = true;
        j += 2;
        break;
      }
      if (j == before) return at(j, "no space before an attribute");
      if (!name_start(doc[j])) return at(j, "bad attribute name");
      const std::size_t an = j;
      while (j < doc.size() && name_char(doc[j])) ++j;
      const std::string attr(doc.substr(an, j - an));
      for (const std::string& a : attrs) {
        if (a == attr) return at(an, "duplicate attribute " + attr);
      }
      attrs.push_back(attr);
      if (j >= doc.size() || doc[j] != '=') return at(j, "attribute without '='");
      ++j;
      if (j >= doc.size() || (doc[j] != '"' && doc[j] != '\'')) return at(j, "unquoted attribute");
      const char quote = doc[j++];
      while (j < doc.size() && doc[j] != quote) {
        if (doc[j] == '<') return at(j, "'<' in an attribute value");
        if (doc[j] == '&') {
          const std::size_t n = entity(j);
          if (n == 0) return at(j, "bad entity reference in an attribute");
          j += n;
          continue;
        }
        ++j;
      }
      if (j >= doc.size()) return at(an, "unterminated attribute value");
      ++j;
    }
    root_seen = true;
    if (!self_closing) open.push_back(name);
    i = j;
  }
  if (!open.empty()) return "unclosed <" + open.back() + ">";
  if (!root_seen) return "no root element";
  return {};
}

}  // namespace seqdiag_test
