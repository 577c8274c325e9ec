// TermTable: interning of action and proposition terms by structural equality.
#include "marca/agents/cas/fact.hpp"

#include <charconv>

namespace marca::agents::cas {

acl::TermStatus copy_term(acl::TermView src, acl::TermWriter& w) noexcept {
  using acl::TermKind;
  if (!src.valid()) return w.status();
  switch (src.kind()) {
    case TermKind::kSymbol: {
      // Stored symbols were validated when first written; reserve_text keeps
      // the bytes as they are.
      const std::string_view t = src.text();
      char* dst = w.reserve_text(TermKind::kSymbol, t.size());
      if (dst == nullptr) return w.status();
      for (std::size_t k = 0; k < t.size(); ++k) dst[k] = t[k];
      return w.status();
    }
    case TermKind::kString: return w.string(src.text());
    case TermKind::kByteString: return w.bytes(src.text());
    case TermKind::kInteger: return w.integer(src.integer());
    case TermKind::kFloat: return w.real(src.real());
    case TermKind::kDateTime: return w.datetime(src.datetime());
    case TermKind::kList: {
      if (w.open() != acl::TermStatus::kOk) return w.status();
      // Recursion depth is bounded by kMaxTermDepth (the writer refuses deeper).
      for (acl::TermView c = src.first_child(); c.valid(); c = c.next()) {
        if (copy_term(c, w) != acl::TermStatus::kOk) return w.status();
      }
      return w.close();
    }
  }
  return w.status();
}

TermRef TermTable::find(acl::TermView view) const noexcept {
  if (!view.valid()) return kNoTerm;
  // A view may be a subterm of a message; copy it into a slot-shaped buffer so
  // that both sides are rooted at node 0 and TermBuffer's operator== applies.
  TermSlot probe;
  acl::TermWriter w(probe);
  if (copy_term(view, w) != acl::TermStatus::kOk || w.finish() != acl::TermStatus::kOk) {
    return kNoTerm;  // too large to be stored, so not stored
  }
  return find_copy(probe);
}

TermRef TermTable::find_copy(const TermSlot& probe) const noexcept {
  for (std::size_t k = 0; k < kSkbTerms; ++k) {
    if (slots_[k].live && slots_[k].term == probe) return static_cast<TermRef>(k);
  }
  return kNoTerm;
}

TermRef TermTable::intern(acl::TermView view, TermStatusCode* status) noexcept {
  auto set = [status](TermStatusCode c) {
    if (status != nullptr) *status = c;
  };
  if (!view.valid()) {
    set(TermStatusCode::kInvalid);
    return kNoTerm;
  }
  if (const TermRef r = find(view); r != kNoTerm) {
    set(TermStatusCode::kOk);
    return r;
  }
  for (std::size_t k = 0; k < kSkbTerms; ++k) {
    Slot& s = slots_[k];
    if (s.live) continue;
    acl::TermWriter w(s.term);
    if (copy_term(view, w) != acl::TermStatus::kOk || w.finish() != acl::TermStatus::kOk) {
      s.term.clear();
      set(TermStatusCode::kTooLarge);
      ++full_;
      return kNoTerm;
    }
    s.refs = 0;
    s.live = true;
    set(TermStatusCode::kOk);
    return static_cast<TermRef>(k);
  }
  ++full_;
  set(TermStatusCode::kTableFull);
  return kNoTerm;
}

TermRef TermTable::intern_kind(std::string_view head, TermStatusCode* status) noexcept {
  acl::TermBuffer<2, 64> buf;
  acl::TermWriter w(buf);
  (void)w.open();
  (void)w.symbol(head);
  (void)w.close();
  if (w.finish() != acl::TermStatus::kOk) {
    if (status != nullptr) *status = TermStatusCode::kInvalid;
    return kNoTerm;
  }
  return intern(buf.root(), status);
}

void TermTable::retain(TermRef r) noexcept {
  if (live(r) && slots_[r].refs < 0xFFFF) ++slots_[r].refs;
}

void TermTable::release(TermRef r) noexcept {
  if (live(r) && slots_[r].refs > 0) --slots_[r].refs;
}

void TermTable::collect() noexcept {
  for (Slot& s : slots_) {
    if (s.live && s.refs == 0) {
      s.live = false;
      s.term.clear();
    }
  }
}

acl::TermView TermTable::view(TermRef r) const noexcept {
  if (!live(r)) return {};
  return slots_[r].term.root();
}

std::size_t TermTable::live_count() const noexcept {
  std::size_t n = 0;
  for (const Slot& s : slots_) n += s.live ? 1U : 0U;
  return n;
}

void TextOut::put(std::string_view s) noexcept {
  if (truncated_ || cap_ == 0) return;
  constexpr std::string_view kMarker = "...";
  if (s.size() <= cap_ - len_) {
    for (char c : s) buf_[len_++] = c;
    return;
  }
  // Does not fit: fill what fits, then overwrite the tail with the marker.
  for (std::size_t k = 0; len_ < cap_ && k < s.size(); ++k) buf_[len_++] = s[k];
  const std::size_t m = kMarker.size() < cap_ ? kMarker.size() : cap_;
  for (std::size_t k = 0; k < m; ++k) buf_[cap_ - m + k] = kMarker[k];
  len_ = cap_;
  truncated_ = true;
}

namespace {

void put_number(TextOut& out, acl::TermView t) noexcept {
  std::array<char, 32> tmp{};
  std::to_chars_result r{};
  if (t.kind() == acl::TermKind::kInteger) {
    r = std::to_chars(tmp.data(), tmp.data() + tmp.size(), t.integer());
  } else {
    r = std::to_chars(tmp.data(), tmp.data() + tmp.size(), t.real());
  }
  if (r.ec != std::errc{}) {
    out.put('?');
    return;
  }
  out.put(std::string_view(tmp.data(), static_cast<std::size_t>(r.ptr - tmp.data())));
}

void put_digits(TextOut& out, unsigned v, int width) noexcept {
  std::array<char, 8> d{};
  for (int k = width - 1; k >= 0; --k) {
    d[static_cast<std::size_t>(k)] = static_cast<char>('0' + v % 10U);
    v /= 10U;
  }
  out.put(std::string_view(d.data(), static_cast<std::size_t>(width)));
}

void format_at(acl::TermView t, TextOut& out, std::size_t depth) noexcept {
  using acl::TermKind;
  if (!t.valid()) {
    out.put("<none>");
    return;
  }
  switch (t.kind()) {
    case TermKind::kSymbol: out.put(t.text()); return;
    case TermKind::kString:
    case TermKind::kByteString: {
      out.put('"');
      for (char c : t.text()) {
        if (c == '"' || c == '\\') out.put('\\');
        out.put(c);
      }
      out.put('"');
      return;
    }
    case TermKind::kInteger:
    case TermKind::kFloat: put_number(out, t); return;
    case TermKind::kDateTime: {
      const acl::DateTime d = t.datetime();
      put_digits(out, d.year, 4);
      put_digits(out, d.month, 2);
      put_digits(out, d.day, 2);
      out.put('T');
      put_digits(out, d.hour, 2);
      put_digits(out, d.minute, 2);
      put_digits(out, d.second, 2);
      put_digits(out, d.millisecond, 3);
      if (d.designator != '\0') out.put(d.designator);
      return;
    }
    case TermKind::kList: {
      if (depth >= acl::kMaxTermDepth) {
        out.put("(...)");
        return;
      }
      out.put('(');
      bool first = true;
      for (acl::TermView c = t.first_child(); c.valid(); c = c.next()) {
        if (!first) out.put(' ');
        first = false;
        format_at(c, out, depth + 1U);
      }
      out.put(')');
      return;
    }
  }
}

}  // namespace

void format_term(acl::TermView t, TextOut& out) noexcept { format_at(t, out, 0); }

}  // namespace marca::agents::cas
