// Sequence diagrams of a simulator acl.log (the paper's Figure 8 as a picture):
// parse the log into events, select a window of them, render self-contained SVG.
// Host-tool code (off the real-time path): it allocates freely.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace marca::seqdiag {

enum class EventKind : unsigned char {
  kMessage,  // an ACL message: one arrow per receiver
  kNote,     // an SKB change ("; <agent> <text>"): a note box on that lifeline
};

struct Event {
  EventKind kind{EventKind::kMessage};
  double t_s{0.0};
  std::size_t line{0};                 // 1-based line of the log where it starts
  std::string agent;                   // message sender, or the note's agent
  std::vector<std::string> receivers;  // messages only, in the message's order
  std::string performative;            // "request", "cancel", ...; empty for notes
  std::string label;                   // shortened content (messages), note text (notes)
  std::string full;                    // tooltip: canonical message, or the note text
};

// One skipped line: `line` is 1-based, `what` says what is wrong with it.
struct LineError {
  std::size_t line{0};
  std::string what;
};

struct Log {
  std::vector<Event> events;  // in file order
  std::vector<LineError> errors;
  [[nodiscard]] std::size_t messages() const noexcept;
  [[nodiscard]] std::size_t notes() const noexcept;
};

// acl.log text: "<t_s> <FIPA-ACL message, SC00070 string form>" or
// "<t_s> ; <agent> <text>" per line; blank lines and '#' lines are comments.
// A malformed line becomes a LineError and parsing goes on with the next line.
// A message whose string literal holds a newline may continue on the next lines.
[[nodiscard]] Log parse_log(std::string_view text);

struct Options {
  std::optional<double> from_s;  // keep events with t_s >= from_s
  std::optional<double> to_s;    // keep events with t_s <= to_s
  std::size_t max_events{200};   // the first N of the window; 0 means no limit
  // Lifelines in this order and only these (messages to or from others lose
  // those arrows, a message left with no arrow is dropped). Empty: every agent,
  // in order of first appearance in the selected events.
  std::vector<std::string> agents;
  // Drop every event whose text (the message's canonical form, or the note)
  // contains one of these, e.g. "(pose robot" for the World Modeller's
  // pose stream, which would fill a mission's diagram.
  std::vector<std::string> exclude;
  std::string title{"acl.log"};
};

struct Diagram {
  std::vector<std::string> lifelines;
  std::vector<Event> events;          // sorted by time (stable: file order within a tick)
  std::size_t selected_events{0};     // in the window and on the lifelines, before max_events
  std::size_t excluded_events{0};     // dropped by Options::exclude
  std::size_t truncated_events{0};    // of those, left out by max_events
  std::vector<std::string> absent_agents;  // asked for in Options::agents, never seen
  std::size_t skipped_lines{0};       // the log's LineErrors, said in the picture's header
  std::string title;
  [[nodiscard]] std::size_t messages() const noexcept;
  [[nodiscard]] std::size_t notes() const noexcept;
};

[[nodiscard]] Diagram select(const Log& log, const Options& options);

// A complete standalone SVG document (UTF-8). Each message is a
// <g class="msg" data-line=.. data-from=.. data-to=.. data-y=..> and each note a
// <g class="note" data-agent=.. data-x=.. data-y=..>, both with a <title>
// tooltip holding the full text, so tools and tests can read the picture back.
[[nodiscard]] std::string render_svg(const Diagram& diagram);

// Helpers, public for the tests.
// An expression as a person reads it (a string :content is read as one): the
// SL tuple "((x))" becomes "(x)", "(action <agent> x)" becomes "x", and an
// agent-identifier becomes its name. Text that does not parse comes back as is.
[[nodiscard]] std::string shorten_content(std::string_view expression);
// Valid UTF-8 without control characters (invalid bytes and controls become '?').
[[nodiscard]] std::string sanitize_utf8(std::string_view text);
// At most max_chars code points of valid UTF-8 text, the last one "…" when cut.
[[nodiscard]] std::string ellipsize(std::string_view utf8, std::size_t max_chars);

}  // namespace marca::seqdiag
