// acl.log -> events -> SVG sequence diagram. Messages are read with the
// project's own SC00070 codec (marca::acl), so the picture shows exactly what
// the agents' parser would have accepted; everything else is plain text work.
#include "marca/seqdiag/seqdiag.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <utility>

#include "marca/acl/codec.hpp"

namespace marca::seqdiag {
namespace {

// ---------------------------------------------------------------- text ----

bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::string_view first_token(std::string_view s) noexcept {
  std::size_t n = 0;
  while (n < s.size() && !is_space(s[n])) ++n;
  return s.substr(0, n);
}

// Seconds as the simulator writes them ("12.340"); finite only.
std::optional<double> parse_seconds(std::string_view token) noexcept {
  if (token.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc{} || end != token.data() + token.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

// Error messages quote what they saw, so that must not break the terminal or
// run on for a whole line.
std::string quote_excerpt(std::string_view s) {
  return "'" + ellipsize(sanitize_utf8(s), 24) + "'";
}

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 8);
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::size_t code_points(std::string_view utf8) noexcept {
  std::size_t n = 0;
  for (const char c : utf8) {
    if ((static_cast<unsigned char>(c) & 0xC0u) != 0x80u) ++n;
  }
  return n;
}

// Fixed-point with `decimals` digits; 'g' formatting when decimals < 0.
std::string fmt(double v, int decimals) {
  char buf[64];
  const int n = decimals < 0 ? std::snprintf(buf, sizeof buf, "%g", v)
                             : std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  if (n <= 0) return {};
  return std::string(buf, std::min(static_cast<std::size_t>(n), sizeof buf - 1));
}

std::string seconds_text(double t_s) { return fmt(t_s, 3); }

// ------------------------------------------------------------- content ----

void put_quoted(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  out += '"';
}

void put_datetime(std::string& out, const acl::DateTime& d) {
  char buf[40];
  const int n = std::snprintf(buf, sizeof buf, "%s%04u%02u%02uT%02u%02u%02u%03u%s",
                              d.sign != '\0' ? (d.sign == '-' ? "-" : "+") : "",
                              static_cast<unsigned>(d.year), static_cast<unsigned>(d.month),
                              static_cast<unsigned>(d.day), static_cast<unsigned>(d.hour),
                              static_cast<unsigned>(d.minute), static_cast<unsigned>(d.second),
                              static_cast<unsigned>(d.millisecond),
                              d.designator == 'Z' ? "Z" : "");
  if (n > 0) out.append(buf, static_cast<std::size_t>(n));
}

// The parser bounds nesting (kMaxTermDepth); this bound only keeps a corrupt
// tree from recursing without end.
constexpr std::size_t kMaxPrintDepth = acl::kMaxTermDepth + 4;

void put_short(std::string& out, const acl::TermView& t, std::size_t depth) {
  if (!t.valid()) return;
  switch (t.kind()) {
    case acl::TermKind::kSymbol: out += t.text(); return;
    case acl::TermKind::kString: put_quoted(out, t.text()); return;
    case acl::TermKind::kInteger: out += std::to_string(t.integer()); return;
    case acl::TermKind::kFloat: out += fmt(t.real(), -1); return;
    case acl::TermKind::kDateTime: put_datetime(out, t.datetime()); return;
    case acl::TermKind::kByteString:
      out += '#';
      out += std::to_string(t.text().size());
      out += '"';
      out += t.text();
      return;
    case acl::TermKind::kList: break;
  }
  if (depth > kMaxPrintDepth) {
    out += "(...)";
    return;
  }
  const acl::TermView head = t.first_child();
  // (agent-identifier :name planner ...) -> planner
  if (head.is_symbol("agent-identifier")) {
    for (acl::TermView c = head.next(); c.valid(); c = c.next()) {
      if (c.is_symbol(":name") && c.next().valid()) {
        const acl::TermView name = c.next();
        if (name.kind() == acl::TermKind::kString || name.kind() == acl::TermKind::kSymbol) {
          out += name.text();
        } else {
          put_short(out, name, depth + 1);
        }
        return;
      }
    }
  }
  // (action <actor> x) -> x: the actor is the receiver, already on the arrow.
  if (head.is_symbol("action") && t.size() == 3) {
    put_short(out, head.next().next(), depth + 1);
    return;
  }
  out += '(';
  std::size_t i = 0;
  for (acl::TermView c = head; c.valid() && i < t.size(); c = c.next(), ++i) {
    if (i > 0) out += ' ';
    put_short(out, c, depth + 1);
  }
  out += ')';
}

std::string short_term(const acl::TermView& root) {
  std::string out;
  // An SL content is a tuple of expressions; with one expression the extra
  // parentheses say nothing, and neither does the "true" condition of an agree.
  const bool tuple = root.is_list() && root.first_child().is_list();
  if (tuple && (root.size() == 1 || (root.size() == 2 && root.child(1).is_symbol("true")))) {
    put_short(out, root.first_child(), 1);
  } else {
    put_short(out, root, 1);
  }
  return sanitize_utf8(out);
}

std::string content_label(const acl::ContentTerm& content) {
  if (content.empty()) return {};
  const acl::TermView root = content.root();
  if (root.kind() == acl::TermKind::kString) return shorten_content(root.text());
  return short_term(root);
}

// --------------------------------------------------------------- lines ----

struct Line {
  std::size_t begin{0};
  std::size_t end{0};  // past the last byte, without '\n' or a trailing '\r'
};

std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> lines;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    std::size_t nl = text.find('\n', begin);
    const bool last = nl == std::string_view::npos;
    if (last) nl = text.size();
    std::size_t end = nl;
    if (end > begin && text[end - 1] == '\r') --end;
    if (!(last && begin == text.size())) lines.push_back({begin, end});
    if (last) break;
    begin = nl + 1;
  }
  return lines;
}

// A line that starts a new entry ("<number> (" or "<number> ;") ends any
// message that a newline inside a string might have continued.
bool looks_like_entry(std::string_view line) noexcept {
  const std::string_view s = trim(line);
  const std::string_view t = first_token(s);
  if (!parse_seconds(t)) return false;
  const std::string_view rest = trim(s.substr(t.size()));
  return !rest.empty() && (rest.front() == '(' || rest.front() == ';');
}

// How far a message may run on past its first line (strings with newlines).
constexpr std::size_t kMaxContinuationLines = 32;

class LogParser {
 public:
  explicit LogParser(std::string_view text)
      : text_(text),
        lines_(split_lines(text)),
        dir_(std::make_unique<acl::AgentDirectory>()),
        msg_(std::make_unique<acl::AclMessage>()) {}

  Log run() {
    for (std::size_t i = 0; i < lines_.size(); ++i) i = entry(i);
    return std::move(log_);
  }

 private:
  std::string_view line_text(std::size_t i) const {
    return text_.substr(lines_[i].begin, lines_[i].end - lines_[i].begin);
  }

  void error(std::size_t i, std::string what) { log_.errors.push_back({i + 1, std::move(what)}); }

  // Returns the index of the last line the entry used.
  std::size_t entry(std::size_t i) {
    const std::string_view raw = line_text(i);
    const std::string_view s = trim(raw);
    if (s.empty() || s.front() == '#') return i;
    const std::string_view time_token = first_token(s);
    const std::optional<double> t_s = parse_seconds(time_token);
    if (!t_s) {
      error(i, "expected the time in seconds first, found " + quote_excerpt(time_token));
      return i;
    }
    if (*t_s < 0.0) {
      error(i, "negative time " + quote_excerpt(time_token));
      return i;
    }
    const std::string_view rest = trim(s.substr(time_token.size()));
    if (rest.empty()) {
      error(i, "nothing after the time");
      return i;
    }
    if (rest.front() == ';') {
      note(i, *t_s, rest.substr(1));
      return i;
    }
    return message(i, *t_s, static_cast<std::size_t>(rest.data() - text_.data()));
  }

  void note(std::size_t i, double t_s, std::string_view body) {
    body = trim(body);
    const std::string_view agent = first_token(body);
    if (agent.empty()) {
      error(i, "SKB note without an agent name (expected '; <agent> <text>')");
      return;
    }
    const std::string_view what = trim(body.substr(agent.size()));
    if (what.empty()) {
      error(i, "SKB note for " + quote_excerpt(agent) + " has no text");
      return;
    }
    Event e;
    e.kind = EventKind::kNote;
    e.t_s = t_s;
    e.line = i + 1;
    e.agent = sanitize_utf8(agent);
    e.label = sanitize_utf8(what);
    e.full = e.label;
    log_.events.push_back(std::move(e));
  }

  static bool may_continue(const acl::ParseResult& r) noexcept {
    return r.code == acl::ParseError::kTruncated || r.code == acl::ParseError::kUnterminatedString;
  }

  std::size_t message(std::size_t i, double t_s, std::size_t start) {
    const std::size_t column0 = start - lines_[i].begin;  // 0-based column of '('
    dir_->clear();
    acl::ParseResult r = acl::parse_message(text_.substr(start, lines_[i].end - start), *dir_, *msg_);
    std::size_t last = i;
    if (r.status == acl::ParseStatus::kError && may_continue(r)) {
      // A newline inside a string literal: try the following lines, one at a time.
      for (std::size_t j = i + 1;
           j < lines_.size() && j - i <= kMaxContinuationLines && !looks_like_entry(line_text(j));
           ++j) {
        dir_->clear();
        const acl::ParseResult rj =
            acl::parse_message(text_.substr(start, lines_[j].end - start), *dir_, *msg_);
        if (rj.ok()) {
          r = rj;
          last = j;
          break;
        }
        if (!may_continue(rj)) break;
      }
    }
    if (r.status == acl::ParseStatus::kError) {
      const std::size_t column = column0 + (r.line <= 1 ? r.column : 1);
      error(i, "bad ACL message at column " + std::to_string(column) + ": " +
                   sanitize_utf8(r.reason()));
      return i;
    }
    const std::size_t stop = lines_[last].end;
    const std::string_view trailing = trim(text_.substr(start + r.consumed, stop - start - r.consumed));
    if (!trailing.empty()) {
      const std::size_t at = static_cast<std::size_t>(trailing.data() - text_.data());
      error(i, "text after the message at column " +
                   std::to_string(at - lines_[i].begin + 1) + ": " + quote_excerpt(trailing));
      return last;
    }
    const acl::AclMessage& m = *msg_;
    if (m.sender == acl::kNoAgent) {
      error(i, "message without :sender (no lifeline to start the arrow)");
      return last;
    }
    if (m.receivers.empty()) {
      error(i, "message without :receiver (no lifeline to end the arrow)");
      return last;
    }
    Event e;
    e.kind = EventKind::kMessage;
    e.t_s = t_s;
    e.line = i + 1;
    e.agent = sanitize_utf8(dir_->name(m.sender));
    for (const acl::AgentId id : m.receivers) e.receivers.push_back(sanitize_utf8(dir_->name(id)));
    e.performative = std::string(acl::to_string(m.performative));
    e.label = content_label(m.content);
    e.full = sanitize_utf8(acl::to_string(m, *dir_));
    log_.events.push_back(std::move(e));
    return last;
  }

  std::string_view text_;
  std::vector<Line> lines_;
  std::unique_ptr<acl::AgentDirectory> dir_;
  std::unique_ptr<acl::AclMessage> msg_;
  Log log_;
};

// ------------------------------------------------------------- drawing ----

struct Style {
  const char* colour;
  bool answer;  // drawn dashed with an open head, as UML draws replies
};

Style style_of(std::string_view p) noexcept {
  if (p == "request" || p == "request-when" || p == "request-whenever") return {"#1f5fbf", false};
  if (p == "cancel") return {"#c0392b", false};
  if (p == "agree") return {"#2e8b3e", true};
  if (p == "inform" || p == "inform-if" || p == "inform-ref" || p == "confirm" ||
      p == "disconfirm") {
    return {"#127a80", true};
  }
  if (p == "refuse") return {"#8e44ad", true};
  if (p == "failure") return {"#d35400", true};
  if (p == "not-understood") return {"#7f8c8d", true};
  if (p == "query-ref" || p == "query-if" || p == "subscribe") return {"#a6780d", false};
  return {"#34495e", false};
}

constexpr double kMargin = 20.0;
constexpr double kTimeRight = 84.0;  // right edge of the timestamp column
constexpr double kLabelPx = 11.0;
constexpr double kLabelCharPx = 0.602 * kLabelPx;  // DejaVu Sans Mono advance
constexpr double kNotePx = 10.0;
constexpr double kNoteCharPx = 0.602 * kNotePx;
constexpr double kNameCharPx = 8.6;  // DejaVu Sans Bold 13 px, a generous average
constexpr double kBoxTop = 62.0;
constexpr double kBoxHeight = 32.0;
constexpr double kMessageRow = 30.0;
constexpr double kSelfRow = 40.0;
constexpr double kNoteRow = 25.0;
constexpr double kGapRow = 16.0;
constexpr double kGapSeconds = 1.0;  // a pause longer than this gets a break mark

constexpr const char* kSans = "DejaVu Sans, Verdana, Arial, sans-serif";
constexpr const char* kMono = "DejaVu Sans Mono, Consolas, Menlo, monospace";

std::size_t chars_for(double width_px, double char_px) noexcept {
  if (width_px <= char_px) return 0;
  return static_cast<std::size_t>(width_px / char_px);
}

class SvgWriter {
 public:
  explicit SvgWriter(const Diagram& d) : d_(d) {
    double longest = 0.0;
    for (const std::string& n : d.lifelines) {
      longest = std::max(longest, static_cast<double>(code_points(n)) * kNameCharPx);
    }
    // Wide enough for most labels between neighbours (the 90th percentile, so
    // that one long content does not stretch the picture), within limits.
    std::vector<double> wanted;
    for (const Event& e : d.events) {
      if (e.kind != EventKind::kMessage || e.receivers.empty()) continue;
      const auto a = index_of(e.agent);
      const auto b = index_of(e.receivers.front());
      if (!a || !b || (*a > *b ? *a - *b : *b - *a) != 1) continue;
      const double chars = static_cast<double>(e.performative.size() + 1 + code_points(e.label));
      wanted.push_back(chars * kLabelCharPx + 24.0);
    }
    double labels = 0.0;
    if (!wanted.empty()) {
      std::sort(wanted.begin(), wanted.end());
      labels = wanted[std::min(wanted.size() - 1, wanted.size() * 9 / 10)];
    }
    col_ = std::clamp(std::max(longest + 40.0, labels), 210.0, 330.0);
    note_max_ = std::round(col_ * 1.35);
    x0_ = kTimeRight + 16.0 + note_max_ / 2.0;
    const double n = static_cast<double>(std::max<std::size_t>(d.lifelines.size(), 1));
    width_ = std::max(x0_ + (n - 1.0) * col_ + note_max_ / 2.0 + kMargin, 560.0);
  }

  std::string run() {
    std::string body;
    double y = kBoxTop + kBoxHeight + 14.0;
    std::string last_time;
    bool first = true;
    double prev_t = 0.0;
    for (const Event& e : d_.events) {
      if (!first && e.t_s - prev_t > kGapSeconds) {
        gap(body, y, e.t_s - prev_t);
        y += kGapRow;
      }
      std::string t = seconds_text(e.t_s);
      const bool show_time = t != last_time;
      last_time = t;
      y = e.kind == EventKind::kNote ? note(body, e, y, show_time ? t : std::string{})
                                     : message(body, e, y, show_time ? t : std::string{});
      prev_t = e.t_s;
      first = false;
    }
    if (d_.events.empty()) {
      body += text_el(width_ / 2.0, y + 18.0, "middle", kSans, 13.0, "#777", "",
                      xml_escape("no events in the selection"));
      y += 36.0;
    }
    const double end_y = y + 8.0;

    std::string out;
    out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    std::string legend;
    const double legend_y = end_y + kBoxHeight + 26.0;
    const double height = legend_block(legend, legend_y) + kMargin;
    out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width_) + "\" height=\"" +
           num(height) + "\" viewBox=\"0 0 " + num(width_) + " " + num(height) + "\">\n";
    out += "<title>" + xml_escape(d_.title) + " sequence diagram</title>\n";
    out += "<rect x=\"0\" y=\"0\" width=\"" + num(width_) + "\" height=\"" + num(height) +
           "\" fill=\"#ffffff\"/>\n";
    header(out);
    for (std::size_t k = 0; k < d_.lifelines.size(); ++k) {
      const double x = lifeline_x(k);
      out += "<line class=\"lifeline\" x1=\"" + num(x) + "\" y1=\"" + num(kBoxTop + kBoxHeight) +
             "\" x2=\"" + num(x) + "\" y2=\"" + num(end_y) +
             "\" stroke=\"#9aa5b4\" stroke-width=\"1\" stroke-dasharray=\"5 4\"/>\n";
    }
    agent_boxes(out, kBoxTop);
    agent_boxes(out, end_y);
    out += body;
    out += legend;
    out += "</svg>\n";
    return out;
  }

 private:
  static std::string num(double v) {
    std::string s = fmt(v, 1);
    if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
    return s;
  }

  static std::string text_el(double x, double y, const char* anchor, const char* family,
                             double px, const char* fill, const char* extra,
                             const std::string& escaped) {
    return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" text-anchor=\"" + anchor +
           "\" font-family=\"" + family + "\" font-size=\"" + num(px) + "\" fill=\"" + fill +
           "\"" + extra + ">" + escaped + "</text>\n";
  }

  double lifeline_x(std::size_t k) const noexcept { return x0_ + static_cast<double>(k) * col_; }

  std::optional<std::size_t> index_of(const std::string& agent) const noexcept {
    for (std::size_t k = 0; k < d_.lifelines.size(); ++k) {
      if (d_.lifelines[k] == agent) return k;
    }
    return std::nullopt;
  }

  void header(std::string& out) const {
    out += text_el(kMargin, 28.0, "start", kSans, 16.0, "#1b2633", " font-weight=\"bold\"",
                   xml_escape(d_.title));
    std::string sub = std::to_string(d_.messages()) + " messages, " + std::to_string(d_.notes()) +
                      " SKB notes";
    if (!d_.events.empty()) {
      sub += ", t = " + seconds_text(d_.events.front().t_s) + " .. " +
             seconds_text(d_.events.back().t_s) + " s";
    }
    if (d_.skipped_lines > 0) {
      sub += "; " + std::to_string(d_.skipped_lines) + " malformed log lines skipped";
    }
    out += text_el(kMargin, 47.0, "start", kSans, 12.0, "#55606e", "", xml_escape(sub));
    if (d_.truncated_events > 0) {
      const std::string cut = "truncated: showing the first " +
                              std::to_string(d_.events.size()) + " of " +
                              std::to_string(d_.selected_events) +
                              " events (--max-events); narrow it with --from/--to";
      out += text_el(width_ - kMargin, 28.0, "end", kSans, 12.0, "#c0392b",
                     " font-weight=\"bold\" class=\"truncated\"", xml_escape(cut));
    }
    out += text_el(kTimeRight, kBoxTop + 20.0, "end", kSans, 11.0, "#55606e",
                   " font-style=\"italic\"", "t [s]");
  }

  void agent_boxes(std::string& out, double top) const {
    const double w = col_ - 44.0;
    for (std::size_t k = 0; k < d_.lifelines.size(); ++k) {
      const double x = lifeline_x(k);
      const std::string& name = d_.lifelines[k];
      out += "<g class=\"agent\"><title>" + xml_escape(name) + "</title>";
      out += "<rect x=\"" + num(x - w / 2.0) + "\" y=\"" + num(top) + "\" width=\"" + num(w) +
             "\" height=\"" + num(kBoxHeight) +
             "\" rx=\"4\" fill=\"#e9eef5\" stroke=\"#4a5a70\" stroke-width=\"1.2\"/>";
      out += text_el(x, top + 21.0, "middle", kSans, 13.0, "#1b2633", " font-weight=\"bold\"",
                     xml_escape(ellipsize(name, chars_for(w - 10.0, kNameCharPx))));
      out += "</g>\n";
    }
  }

  void gap(std::string& out, double y, double dt_s) const {
    const double ly = y + kGapRow / 2.0;
    out += "<line class=\"gap\" x1=\"" + num(kTimeRight + 8.0) + "\" y1=\"" + num(ly) + "\" x2=\"" +
           num(width_ - kMargin) + "\" y2=\"" + num(ly) +
           "\" stroke=\"#d0d5dc\" stroke-width=\"1\" stroke-dasharray=\"2 3\"/>\n";
    out += text_el(kTimeRight, ly + 4.0, "end", kSans, 10.0, "#8a939e", " font-style=\"italic\"",
                   xml_escape("+" + fmt(dt_s, 1) + " s"));
  }

  void time_label(std::string& out, double y, const std::string& t) const {
    if (t.empty()) return;
    out += text_el(kTimeRight, y, "end", kMono, 11.0, "#3d4752", "", xml_escape(t));
  }

  static std::string tooltip(const Event& e) {
    std::string s = "t = " + seconds_text(e.t_s) + " s (line " + std::to_string(e.line) + ")\n";
    if (e.kind == EventKind::kNote) s += e.agent + ": ";
    s += e.full;
    return "<title>" + xml_escape(s) + "</title>";
  }

  static void arrow_head(std::string& out, double tip_x, double y, double dir, const Style& st) {
    const double bx = tip_x - dir * 9.0;
    if (st.answer) {
      out += "<polyline points=\"" + num(bx) + "," + num(y - 4.5) + " " + num(tip_x) + "," +
             num(y) + " " + num(bx) + "," + num(y + 4.5) + "\" fill=\"none\" stroke=\"" +
             st.colour + "\" stroke-width=\"1.4\"/>";
    } else {
      out += "<polygon points=\"" + num(bx) + "," + num(y - 4.5) + " " + num(tip_x) + "," +
             num(y) + " " + num(bx) + "," + num(y + 4.5) + "\" fill=\"" + st.colour + "\"/>";
    }
  }

  std::string label_el(double x, double y, const char* anchor, const Event& e,
                       const Style& st, double room_px) const {
    const std::size_t budget = chars_for(room_px, kLabelCharPx);
    const std::size_t perf = e.performative.size();
    std::string content;
    if (!e.label.empty() && budget > perf + 4) content = ellipsize(e.label, budget - perf - 1);
    std::string inner = "<tspan font-weight=\"bold\" fill=\"" + std::string(st.colour) + "\">" +
                        xml_escape(e.performative) + "</tspan>";
    if (!content.empty()) inner += " " + xml_escape(content);
    return text_el(x, y, anchor, kMono, kLabelPx, "#222b35", "", inner);
  }

  double message(std::string& out, const Event& e, double top, const std::string& t) const {
    const std::optional<std::size_t> from = index_of(e.agent);
    std::vector<std::size_t> to;
    for (const std::string& r : e.receivers) {
      if (const auto k = index_of(r)) to.push_back(*k);
    }
    if (!from || to.empty()) return top;  // select() keeps only drawable messages
    const Style st = style_of(e.performative);
    const double sx = lifeline_x(*from);
    std::string receivers;
    for (const std::string& r : e.receivers) receivers += (receivers.empty() ? "" : ",") + r;

    const bool self = to.size() == 1 && to.front() == *from;
    const double arrow_y = top + (self ? 24.0 : 19.0);
    out += "<g class=\"msg\" data-line=\"" + std::to_string(e.line) + "\" data-perf=\"" +
           xml_escape(e.performative) + "\" data-from=\"" + xml_escape(e.agent) +
           "\" data-to=\"" + xml_escape(receivers) + "\" data-t=\"" + seconds_text(e.t_s) +
           "\" data-y=\"" + num(arrow_y) + "\">" + tooltip(e);
    const std::string dash = st.answer ? " stroke-dasharray=\"6 4\"" : "";
    if (self) {
      // A message to itself: a loop on the right of the lifeline.
      const double y1 = arrow_y - 12.0;
      out += "<polyline points=\"" + num(sx) + "," + num(y1) + " " + num(sx + 30.0) + "," +
             num(y1) + " " + num(sx + 30.0) + "," + num(arrow_y) + " " + num(sx + 2.0) + "," +
             num(arrow_y) + "\" fill=\"none\" stroke=\"" + st.colour + "\" stroke-width=\"1.4\"" +
             dash + "/>";
      arrow_head(out, sx, arrow_y, -1.0, st);
      out += label_el(sx + 38.0, arrow_y - 2.0, "start", e, st, col_ - 48.0);
    } else {
      std::size_t nearest = to.front();
      for (const std::size_t k : to) {
        if (k == *from) continue;
        const double dk = std::fabs(lifeline_x(k) - sx);
        const double dn = std::fabs(lifeline_x(nearest) - sx);
        if (nearest == *from || dk < dn) nearest = k;
      }
      for (const std::size_t k : to) {
        if (k == *from) continue;  // a multicast that includes the sender
        const double rx = lifeline_x(k);
        const double dir = rx > sx ? 1.0 : -1.0;
        out += "<line x1=\"" + num(sx) + "\" y1=\"" + num(arrow_y) + "\" x2=\"" +
               num(rx - dir * 2.0) + "\" y2=\"" + num(arrow_y) + "\" stroke=\"" + st.colour +
               "\" stroke-width=\"1.4\"" + dash + "/>";
        arrow_head(out, rx, arrow_y, dir, st);
      }
      if (to.size() > 1) {
        // Several arrows leave this lifeline: a dot marks where they start.
        out += "<circle cx=\"" + num(sx) + "\" cy=\"" + num(arrow_y) + "\" r=\"3\" fill=\"" +
               st.colour + "\"/>";
      }
      const double nx = lifeline_x(nearest);
      out += label_el((sx + nx) / 2.0, arrow_y - 6.0, "middle", e, st, std::fabs(nx - sx) - 14.0);
    }
    out += "</g>\n";
    time_label(out, arrow_y + 4.0, t);
    return top + (self ? kSelfRow : kMessageRow);
  }

  double note(std::string& out, const Event& e, double top, const std::string& t) const {
    const std::optional<std::size_t> at = index_of(e.agent);
    if (!at) return top;
    const double x = lifeline_x(*at);
    const std::string text = ellipsize(e.label, chars_for(note_max_ - 14.0, kNoteCharPx));
    const double w = std::min(note_max_, static_cast<double>(code_points(text)) * kNoteCharPx + 14.0);
    const double h = 18.0;
    const double left = x - w / 2.0;
    const double y = top + 3.0;
    const char* fill = "#fff8dc";
    const char* stroke = "#c8b560";
    if (!e.label.empty() && e.label.front() == '+') {
      fill = "#eaf6ea";
      stroke = "#5a9a5a";
    } else if (!e.label.empty() && e.label.front() == '-') {
      fill = "#fbecec";
      stroke = "#b86060";
    }
    constexpr double kFold = 6.0;
    out += "<g class=\"note\" data-line=\"" + std::to_string(e.line) + "\" data-agent=\"" +
           xml_escape(e.agent) + "\" data-t=\"" + seconds_text(e.t_s) + "\" data-x=\"" + num(x) +
           "\" data-y=\"" + num(y + h / 2.0) + "\">" + tooltip(e);
    // A UML note: a box with its top-right corner folded.
    out += "<path d=\"M" + num(left) + "," + num(y) + " H" + num(left + w - kFold) + " L" +
           num(left + w) + "," + num(y + kFold) + " V" + num(y + h) + " H" + num(left) +
           " Z\" fill=\"" + fill + "\" stroke=\"" + stroke + "\" stroke-width=\"1\"/>";
    out += "<path d=\"M" + num(left + w - kFold) + "," + num(y) + " V" + num(y + kFold) + " H" +
           num(left + w) + "\" fill=\"none\" stroke=\"" + stroke + "\" stroke-width=\"1\"/>";
    out += text_el(x, y + 12.8, "middle", kMono, kNotePx, "#333c47", "", xml_escape(text));
    out += "</g>\n";
    time_label(out, y + 13.0, t);
    return top + kNoteRow;
  }

  // The performatives in the picture, each with its arrow; returns the bottom.
  double legend_block(std::string& out, double y) const {
    std::vector<std::string> used;
    for (const Event& e : d_.events) {
      if (e.kind == EventKind::kMessage &&
          std::find(used.begin(), used.end(), e.performative) == used.end()) {
        used.push_back(e.performative);
      }
    }
    bool added = false;
    bool removed = false;
    for (const Event& e : d_.events) {
      if (e.kind != EventKind::kNote || e.label.empty()) continue;
      added = added || e.label.front() == '+';
      removed = removed || e.label.front() == '-';
    }
    if (used.empty()) return y;
    double x = kMargin;
    out += "<g class=\"legend\">";
    for (const std::string& p : used) {
      const Style st = style_of(p);
      const double w = 36.0 + static_cast<double>(p.size()) * 7.0 + 18.0;
      if (x + w > width_ - kMargin && x > kMargin) {
        x = kMargin;
        y += 20.0;
      }
      out += "<line x1=\"" + num(x) + "\" y1=\"" + num(y - 4.0) + "\" x2=\"" + num(x + 26.0) +
             "\" y2=\"" + num(y - 4.0) + "\" stroke=\"" + st.colour + "\" stroke-width=\"1.4\"" +
             (st.answer ? " stroke-dasharray=\"6 4\"" : "") + "/>";
      arrow_head(out, x + 30.0, y - 4.0, 1.0, st);
      out += text_el(x + 36.0, y, "start", kSans, 11.0, st.colour, "", xml_escape(p));
      x += w;
    }
    // The note colours, after the arrows.
    const struct {
      bool shown;
      const char* fill;
      const char* stroke;
      const char* text;
    } notes[] = {{added, "#eaf6ea", "#5a9a5a", "+ fact added to the SKB"},
                 {removed, "#fbecec", "#b86060", "\xE2\x88\x92 fact removed from the SKB"}};
    for (const auto& n : notes) {
      if (!n.shown) continue;
      const double w = 36.0 + static_cast<double>(code_points(n.text)) * 7.0;
      if (x + w > width_ - kMargin && x > kMargin) {
        x = kMargin;
        y += 20.0;
      }
      out += "<rect x=\"" + num(x) + "\" y=\"" + num(y - 11.0) + "\" width=\"26\" height=\"13\" fill=\"" +
             n.fill + "\" stroke=\"" + n.stroke + "\" stroke-width=\"1\"/>";
      out += text_el(x + 32.0, y, "start", kSans, 11.0, "#55606e", "", xml_escape(n.text));
      x += w;
    }
    out += "</g>\n";
    return y + 6.0;
  }

  const Diagram& d_;
  double col_{210.0};
  double note_max_{280.0};
  double x0_{0.0};
  double width_{0.0};
};

}  // namespace

// ---------------------------------------------------------------- public ----

std::size_t Log::messages() const noexcept {
  return static_cast<std::size_t>(std::count_if(
      events.begin(), events.end(), [](const Event& e) { return e.kind == EventKind::kMessage; }));
}

std::size_t Log::notes() const noexcept { return events.size() - messages(); }

std::size_t Diagram::messages() const noexcept {
  return static_cast<std::size_t>(std::count_if(
      events.begin(), events.end(), [](const Event& e) { return e.kind == EventKind::kMessage; }));
}

std::size_t Diagram::notes() const noexcept { return events.size() - messages(); }

Log parse_log(std::string_view text) { return LogParser(text).run(); }

Diagram select(const Log& log, const Options& options) {
  Diagram d;
  d.title = options.title;
  d.skipped_lines = log.errors.size();
  std::vector<std::string> wanted;
  for (const std::string& a : options.agents) {
    if (std::find(wanted.begin(), wanted.end(), a) == wanted.end()) wanted.push_back(a);
  }
  const auto is_wanted = [&](const std::string& a) {
    return wanted.empty() || std::find(wanted.begin(), wanted.end(), a) != wanted.end();
  };

  for (const Event& e : log.events) {
    if (options.from_s && e.t_s < *options.from_s) continue;
    if (options.to_s && e.t_s > *options.to_s) continue;
    if (!is_wanted(e.agent)) continue;
    if (std::any_of(options.exclude.begin(), options.exclude.end(),
                    [&](const std::string& x) { return !x.empty() && e.full.find(x) != std::string::npos; })) {
      ++d.excluded_events;
      continue;
    }
    Event kept = e;
    if (e.kind == EventKind::kMessage) {
      kept.receivers.clear();
      for (const std::string& r : e.receivers) {
        if (is_wanted(r)) kept.receivers.push_back(r);
      }
      if (kept.receivers.empty()) continue;
    }
    d.events.push_back(std::move(kept));
  }
  std::stable_sort(d.events.begin(), d.events.end(),
                   [](const Event& a, const Event& b) { return a.t_s < b.t_s; });
  d.selected_events = d.events.size();
  if (options.max_events > 0 && d.events.size() > options.max_events) {
    d.truncated_events = d.events.size() - options.max_events;
    d.events.resize(options.max_events);
  }

  std::vector<std::string> seen;
  const auto see = [&](const std::string& a) {
    if (std::find(seen.begin(), seen.end(), a) == seen.end()) seen.push_back(a);
  };
  for (const Event& e : d.events) {
    see(e.agent);
    for (const std::string& r : e.receivers) see(r);
  }
  if (wanted.empty()) {
    d.lifelines = std::move(seen);
  } else {
    d.lifelines = wanted;
    for (const std::string& a : wanted) {
      if (std::find(seen.begin(), seen.end(), a) == seen.end()) d.absent_agents.push_back(a);
    }
  }
  return d;
}

std::string render_svg(const Diagram& diagram) { return SvgWriter(diagram).run(); }

std::string shorten_content(std::string_view expression) {
  // Read the text as the :content of a bare message, with the codec itself;
  // anything else in that message means the text was not one expression.
  auto dir = std::make_unique<acl::AgentDirectory>();
  auto msg = std::make_unique<acl::AclMessage>();
  std::string wrapped = "(inform :content ";
  wrapped += expression;
  wrapped += ')';
  const acl::ParseResult r = acl::parse_message(wrapped, *dir, *msg);
  if (r.ok() && trim(std::string_view(wrapped).substr(r.consumed)).empty() && !msg->content.empty()) {
    auto bare = std::make_unique<acl::AclMessage>();
    bare->content = msg->content;
    if (*bare == *msg) return short_term(msg->content.root());
  }
  std::string flat;
  for (const char c : trim(expression)) {
    if (is_space(c)) {
      if (!flat.empty() && flat.back() != ' ') flat += ' ';
    } else {
      flat += c;
    }
  }
  return sanitize_utf8(flat);
}

std::string sanitize_utf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  std::size_t i = 0;
  while (i < text.size()) {
    const unsigned c = byte(i);
    if (c < 0x80u) {
      if (c == '\t' || c == '\n' || c == '\r') {
        out += ' ';
      } else if (c < 0x20u || c == 0x7Fu) {
        out += '?';  // XML 1.0 has no place for other control characters
      } else {
        out += static_cast<char>(c);
      }
      ++i;
      continue;
    }
    // Well-formed sequences only (RFC 3629): no overlongs, no surrogates, and
    // none of U+FFFE/U+FFFF, which XML also forbids.
    std::size_t len = 0;
    unsigned lo = 0x80u;
    unsigned hi = 0xBFu;
    if (c >= 0xC2u && c <= 0xDFu) {
      len = 2;
    } else if (c >= 0xE0u && c <= 0xEFu) {
      len = 3;
      if (c == 0xE0u) lo = 0xA0u;
      if (c == 0xEDu) hi = 0x9Fu;
    } else if (c >= 0xF0u && c <= 0xF4u) {
      len = 4;
      if (c == 0xF0u) lo = 0x90u;
      if (c == 0xF4u) hi = 0x8Fu;
    }
    bool ok = len > 0 && i + len <= text.size();
    if (ok) {
      const unsigned c1 = byte(i + 1);
      ok = c1 >= lo && c1 <= hi;
      for (std::size_t k = 2; ok && k < len; ++k) {
        const unsigned ck = byte(i + k);
        ok = ck >= 0x80u && ck <= 0xBFu;
      }
      if (ok && len == 3 && c == 0xEFu && c1 == 0xBFu && byte(i + 2) >= 0xBEu) ok = false;
    }
    if (!ok) {
      out += '?';
      ++i;
      continue;
    }
    out.append(text.substr(i, len));
    i += len;
  }
  return out;
}

std::string ellipsize(std::string_view utf8, std::size_t max_chars) {
  if (code_points(utf8) <= max_chars) return std::string(utf8);
  if (max_chars == 0) return {};
  std::size_t kept = 0;
  std::size_t i = 0;
  while (i < utf8.size()) {
    if ((static_cast<unsigned char>(utf8[i]) & 0xC0u) != 0x80u) {
      if (kept == max_chars - 1) break;
      ++kept;
    }
    ++i;
  }
  return std::string(utf8.substr(0, i)) + "\xE2\x80\xA6";  // U+2026 HORIZONTAL ELLIPSIS
}

}  // namespace marca::seqdiag
