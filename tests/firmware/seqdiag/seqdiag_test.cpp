// marca::seqdiag: the acl.log parser (good and bad lines, line numbers), the
// selection (lifeline order, window, --agents, --max-events) and the SVG (read
// back through its data- attributes: arrows in time order, notes on the right
// lifeline, escaping, ellipsis with the full text in the tooltip).
#include "marca/seqdiag/seqdiag.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "xml_check.hpp"

namespace sd = marca::seqdiag;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string figure8_log() { return slurp(std::string(SEQDIAG_TEST_DIR) + "/data/figure8.acl.log"); }

std::string msg(double t, const std::string& perf, const std::string& from, const std::string& to,
                const std::string& content_sl) {
  char head[32];
  std::snprintf(head, sizeof head, "%.3f ", t);
  return std::string(head) + "(" + perf + " :sender (agent-identifier :name " + from +
         ") :receiver (set (agent-identifier :name " + to + ")) :content " + content_sl +
         " :conversation-id c1)";
}

// Attributes of every <g class="KIND" ...> in document order.
std::vector<std::map<std::string, std::string>> groups(const std::string& svg,
                                                       const std::string& kind) {
  std::vector<std::map<std::string, std::string>> out;
  const std::regex g("<g class=\"" + kind + "\"([^>]*)>");
  const std::regex attr("(data-[a-z]+)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), g); it != std::sregex_iterator(); ++it) {
    std::map<std::string, std::string> m;
    const std::string attrs = (*it)[1];
    for (auto a = std::sregex_iterator(attrs.begin(), attrs.end(), attr);
         a != std::sregex_iterator(); ++a) {
      m[(*a)[1]] = (*a)[2];
    }
    out.push_back(m);
  }
  return out;
}

// x of each lifeline, read from the dashed <line class="lifeline">, in order.
std::vector<double> lifeline_xs(const std::string& svg) {
  std::vector<double> xs;
  const std::regex l("<line class=\"lifeline\" x1=\"([0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), l); it != std::sregex_iterator(); ++it) {
    xs.push_back(std::stod((*it)[1]));
  }
  return xs;
}

TEST(SeqdiagParse, ReadsMessagesNotesCommentsAndBlankLines) {
  const std::string text =
      "# a comment\n"
      "\n" +
      msg(12.34, "request", "agenda", "planner",
          "\"((action (agent-identifier :name planner) (plan (go-to \\\"Ana's office\\\"))))\"") +
      "\n"
      "   \t\n"
      "12.345 ; planner +I Done((plan (go-to \"Ana's office\")))\r\n"
      "  # indented comment\n";
  const sd::Log log = sd::parse_log(text);
  EXPECT_TRUE(log.errors.empty()) << log.errors.front().what;
  ASSERT_EQ(log.events.size(), 2u);
  const sd::Event& m = log.events[0];
  EXPECT_EQ(m.kind, sd::EventKind::kMessage);
  EXPECT_DOUBLE_EQ(m.t_s, 12.34);
  EXPECT_EQ(m.line, 3u);
  EXPECT_EQ(m.agent, "agenda");
  EXPECT_EQ(m.receivers, std::vector<std::string>{"planner"});
  EXPECT_EQ(m.performative, "request");
  // The SL tuple and the action wrapper are gone; the receiver is the actor.
  EXPECT_EQ(m.label, "(plan (go-to \"Ana's office\"))");
  EXPECT_NE(m.full.find(":conversation-id c1"), std::string::npos);
  const sd::Event& n = log.events[1];
  EXPECT_EQ(n.kind, sd::EventKind::kNote);
  EXPECT_EQ(n.line, 5u);
  EXPECT_EQ(n.agent, "planner");
  EXPECT_EQ(n.label, "+I Done((plan (go-to \"Ana's office\")))");
  EXPECT_EQ(log.messages(), 1u);
  EXPECT_EQ(log.notes(), 1u);
}

TEST(SeqdiagParse, BadLinesAreReportedWithTheirLineNumberAndSkipped) {
  const std::string good = msg(1.0, "inform", "a", "b", "(x)");
  const std::string text =
      good + "\n"                                                     // 1
      "abc (inform :sender (agent-identifier :name a))\n"            // 2 bad time
      "3.0\n"                                                         // 3 nothing after
      "4.0 (informx :sender (agent-identifier :name a))\n"           // 4 bad performative
      "5.0 ;\n"                                                       // 5 note without agent
      "6.0 ; planner\n"                                               // 6 note without text
      "7.0 (inform :receiver (set (agent-identifier :name b)))\n"    // 7 no sender
      "8.0 (inform :sender (agent-identifier :name a))\n"            // 8 no receiver
      + good + " junk\n"                                              // 9 trailing text
      "-1.0 ; a x\n"                                                  // 10 negative time
      "nan ; a x\n"                                                   // 11 not finite
      "12.0 (inform :sender\n"                                        // 12 truncated
      + good + "\n";                                                  // 13 good again
  const sd::Log log = sd::parse_log(text);
  ASSERT_EQ(log.events.size(), 2u);
  EXPECT_EQ(log.events[0].line, 1u);
  EXPECT_EQ(log.events[1].line, 13u);
  std::vector<std::size_t> lines;
  for (const sd::LineError& e : log.errors) {
    lines.push_back(e.line);
    EXPECT_FALSE(e.what.empty());
  }
  EXPECT_EQ(lines, (std::vector<std::size_t>{2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
  const auto what = [&](std::size_t line) {
    for (const sd::LineError& e : log.errors) {
      if (e.line == line) return e.what;
    }
    return std::string{};
  };
  EXPECT_NE(what(2).find("time"), std::string::npos) << what(2);
  EXPECT_NE(what(4).find("column 6"), std::string::npos) << what(4);
  EXPECT_NE(what(4).find("informx"), std::string::npos) << what(4);
  EXPECT_NE(what(7).find(":sender"), std::string::npos) << what(7);
  EXPECT_NE(what(8).find(":receiver"), std::string::npos) << what(8);
  EXPECT_NE(what(9).find("junk"), std::string::npos) << what(9);
  EXPECT_NE(what(10).find("negative"), std::string::npos) << what(10);
}

TEST(SeqdiagParse, AStringWithANewlineContinuesOnTheNextLine) {
  const std::string text =
      "1.0 (inform :sender (agent-identifier :name a) :receiver (set (agent-identifier :name b))"
      " :content \"(say \\\"line one\nline two\\\")\")\n" +
      msg(2.0, "agree", "b", "a", "(ok)") + "\n";
  const sd::Log log = sd::parse_log(text);
  EXPECT_TRUE(log.errors.empty());
  ASSERT_EQ(log.events.size(), 2u);
  EXPECT_EQ(log.events[0].line, 1u);
  EXPECT_EQ(log.events[0].label, "(say \"line one line two\")");
  EXPECT_EQ(log.events[1].line, 3u);
}

TEST(SeqdiagParse, AnUnterminatedStringDoesNotSwallowTheNextEntry) {
  const std::string text = "1.0 (inform :sender (agent-identifier :name a) :receiver (set "
                           "(agent-identifier :name b)) :content \"(oops)\n" +
                           msg(2.0, "agree", "b", "a", "(ok)") + "\n";
  const sd::Log log = sd::parse_log(text);
  ASSERT_EQ(log.errors.size(), 1u);
  EXPECT_EQ(log.errors[0].line, 1u);
  ASSERT_EQ(log.events.size(), 1u);
  EXPECT_EQ(log.events[0].line, 2u);
}

TEST(SeqdiagContent, ShortensTheWaysAPersonWouldReadIt) {
  EXPECT_EQ(sd::shorten_content("((action (agent-identifier :name nav) (go-to p1)))"), "(go-to p1)");
  EXPECT_EQ(sd::shorten_content("((done (go-to p1)))"), "(done (go-to p1))");
  EXPECT_EQ(sd::shorten_content("(pose robot 1.5 2 0)"), "(pose robot 1.5 2 0)");
  // Not one expression: the raw text, whitespace folded.
  EXPECT_EQ(sd::shorten_content("a)  (b"), "a) (b");
  EXPECT_EQ(sd::shorten_content("x :sender y"), "x :sender y");
}

TEST(SeqdiagText, SanitizeAndEllipsizeKeepValidUtf8) {
  EXPECT_EQ(sd::sanitize_utf8("a\tb\x01" "c"), "a b?c");
  EXPECT_EQ(sd::sanitize_utf8("\xC3\xA9t\xC3"), "\xC3\xA9t?");
  EXPECT_EQ(sd::sanitize_utf8("\xED\xA0\x80"), "???");      // a surrogate
  EXPECT_EQ(sd::sanitize_utf8("\xEF\xBF\xBF"), "???");      // U+FFFF
  EXPECT_EQ(sd::sanitize_utf8("\xC0\xAF"), "??");           // overlong '/'
  EXPECT_EQ(sd::ellipsize("abcdef", 6), "abcdef");
  EXPECT_EQ(sd::ellipsize("abcdef", 4), "abc\xE2\x80\xA6");
  EXPECT_EQ(sd::ellipsize("\xC3\xA9\xC3\xA9\xC3\xA9", 2), "\xC3\xA9\xE2\x80\xA6");
}

TEST(SeqdiagSelect, LifelinesInOrderOfFirstAppearance) {
  const std::string text = "1.0 ; planner +I x\n" + msg(2.0, "request", "agenda", "planner", "(x)") +
                           "\n" + msg(3.0, "request", "planner", "plan-sequencer", "(y)") + "\n" +
                           msg(4.0, "inform", "navigational", "agenda", "(z)") + "\n";
  const sd::Diagram d = sd::select(sd::parse_log(text), {});
  EXPECT_EQ(d.lifelines,
            (std::vector<std::string>{"planner", "agenda", "plan-sequencer", "navigational"}));
  EXPECT_EQ(d.messages(), 3u);
  EXPECT_EQ(d.notes(), 1u);
}

TEST(SeqdiagSelect, AgentsOptionOrdersAndFilters) {
  const sd::Log log = sd::parse_log(figure8_log());
  sd::Options o;
  o.agents = {"navigational", "plan-sequencer", "ghost"};
  const sd::Diagram d = sd::select(log, o);
  EXPECT_EQ(d.lifelines, (std::vector<std::string>{"navigational", "plan-sequencer", "ghost"}));
  EXPECT_EQ(d.absent_agents, std::vector<std::string>{"ghost"});
  ASSERT_FALSE(d.events.empty());
  for (const sd::Event& e : d.events) {
    EXPECT_TRUE(e.agent == "navigational" || e.agent == "plan-sequencer") << e.agent;
    for (const std::string& r : e.receivers) {
      EXPECT_TRUE(r == "navigational" || r == "plan-sequencer") << r;
    }
  }
}

TEST(SeqdiagSelect, TimeWindowAndMaxEventsAreSaidInThePicture) {
  const sd::Log log = sd::parse_log(figure8_log());
  sd::Options o;
  o.from_s = 21.0;
  o.to_s = 21.31;
  const sd::Diagram w = sd::select(log, o);
  ASSERT_FALSE(w.events.empty());
  for (const sd::Event& e : w.events) {
    EXPECT_GE(e.t_s, 21.0);
    EXPECT_LE(e.t_s, 21.31);
  }
  EXPECT_EQ(w.truncated_events, 0u);
  EXPECT_EQ(sd::render_svg(w).find("truncated"), std::string::npos);

  o = {};
  o.max_events = 5;
  const sd::Diagram t = sd::select(log, o);
  EXPECT_EQ(t.events.size(), 5u);
  EXPECT_EQ(t.selected_events, log.events.size());
  EXPECT_EQ(t.truncated_events, log.events.size() - 5);
  const std::string svg = sd::render_svg(t);
  EXPECT_NE(svg.find("showing the first 5 of " + std::to_string(log.events.size())),
            std::string::npos);
}

TEST(SeqdiagSelect, EventsAreSortedByTimeKeepingFileOrderWithinATick) {
  const std::string text = msg(2.0, "agree", "b", "a", "(two)") + "\n" +
                           msg(1.0, "request", "a", "b", "(one)") + "\n" +
                           msg(2.0, "inform", "b", "a", "(three)") + "\n";
  const sd::Diagram d = sd::select(sd::parse_log(text), {});
  ASSERT_EQ(d.events.size(), 3u);
  EXPECT_EQ(d.events[0].label, "(one)");
  EXPECT_EQ(d.events[1].label, "(two)");
  EXPECT_EQ(d.events[2].label, "(three)");
}

TEST(SeqdiagSvg, Figure8CancelChainRunsDownInTimeOrder) {
  const sd::Log log = sd::parse_log(figure8_log());
  EXPECT_TRUE(log.errors.empty()) << log.errors.front().line << ": " << log.errors.front().what;
  const sd::Diagram d = sd::select(log, {});
  EXPECT_EQ(d.lifelines, (std::vector<std::string>{"agenda", "planner", "world-modeller",
                                                   "plan-sequencer", "navigational"}));
  const std::string svg = sd::render_svg(d);
  const auto msgs = groups(svg, "msg");
  ASSERT_EQ(msgs.size(), log.messages());
  double prev_y = -1.0;
  double prev_t = -1.0;
  std::vector<std::string> cancels;
  for (const auto& m : msgs) {
    const double y = std::stod(m.at("data-y"));
    const double t = std::stod(m.at("data-t"));
    EXPECT_GT(y, prev_y);
    EXPECT_GE(t, prev_t);
    prev_y = y;
    prev_t = t;
    if (m.at("data-perf") == "cancel") cancels.push_back(m.at("data-from") + ">" + m.at("data-to"));
  }
  // The chain of Figure 8, top to bottom.
  EXPECT_EQ(cancels, (std::vector<std::string>{"agenda>planner", "planner>plan-sequencer",
                                               "plan-sequencer>navigational"}));
}

TEST(SeqdiagSvg, IsWellFormedXmlEvenForHostileText) {
  const std::string text =
      msg(1.0, "inform", "a", "b", "\"<script>&amp; \\\"quoted\\\" 'x' \x01\xFF\xC3\xA9\"") + "\n" +
      "2.0 ; a <b>&</b> \"it's\" \x7F\xED\xA0\x80\n" + msg(3.0, "request", "a", "a", "(self)") +
      "\n";
  const sd::Log log = sd::parse_log(text);
  ASSERT_EQ(log.events.size(), 3u);
  const std::string svg = sd::render_svg(sd::select(log, {}));
  EXPECT_EQ(seqdiag_test::xml_error(svg), "");
  EXPECT_EQ(svg.find("<script>"), std::string::npos);
  EXPECT_EQ(seqdiag_test::xml_error(sd::render_svg(sd::select(sd::Log{}, {}))), "");
  EXPECT_EQ(seqdiag_test::xml_error(sd::render_svg(sd::select(sd::parse_log(figure8_log()), {}))),
            "");
}

TEST(SeqdiagSvg, NotesSitOnTheirAgentsLifeline) {
  const sd::Log log = sd::parse_log(figure8_log());
  const sd::Diagram d = sd::select(log, {});
  const std::string svg = sd::render_svg(d);
  const std::vector<double> xs = lifeline_xs(svg);
  ASSERT_EQ(xs.size(), d.lifelines.size());
  const auto notes = groups(svg, "note");
  ASSERT_EQ(notes.size(), log.notes());
  for (const auto& n : notes) {
    const auto it = std::find(d.lifelines.begin(), d.lifelines.end(), n.at("data-agent"));
    ASSERT_NE(it, d.lifelines.end());
    EXPECT_DOUBLE_EQ(std::stod(n.at("data-x")),
                     xs[static_cast<std::size_t>(it - d.lifelines.begin())])
        << n.at("data-agent");
  }
  // The first note of the cancel chain belongs to the agenda, at 21.300 s.
  const auto cancel_note = std::find_if(notes.begin(), notes.end(),
                                        [](const auto& n) { return n.at("data-t") == "21.300"; });
  ASSERT_NE(cancel_note, notes.end());
  EXPECT_EQ(cancel_note->at("data-agent"), "agenda");
}

TEST(SeqdiagSvg, LongContentIsEllipsisedWithTheFullTextInTheTooltip) {
  std::string longer = "(go-to";
  for (int i = 0; i < 40; ++i) longer += " waypoint-" + std::to_string(i);
  longer += " end-of-list)";
  const std::string text = msg(1.0, "request", "a", "b", longer) + "\n";
  const std::string svg = sd::render_svg(sd::select(sd::parse_log(text), {}));
  EXPECT_NE(svg.find("\xE2\x80\xA6</text>"), std::string::npos);  // the label ends in "…"
  const std::size_t title = svg.find("<title>t = 1.000 s (line 1)");
  ASSERT_NE(title, std::string::npos);
  const std::size_t title_end = svg.find("</title>", title);
  EXPECT_NE(svg.substr(title, title_end - title).find("end-of-list"), std::string::npos);
}

TEST(SeqdiagSvg, MulticastDrawsOneArrowHeadPerReceiver) {
  const std::string text =
      "1.0 (inform :sender (agent-identifier :name sentry) :receiver (set (agent-identifier :name "
      "a) (agent-identifier :name b)) :content \"(alert collision)\")\n";
  const sd::Diagram d = sd::select(sd::parse_log(text), {});
  const std::string svg = sd::render_svg(d);
  const auto msgs = groups(svg, "msg");
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].at("data-to"), "a,b");
  const std::size_t g = svg.find("<g class=\"msg\"");
  const std::string body = svg.substr(g, svg.find("</g>", g) - g);
  std::size_t heads = 0;
  for (std::size_t p = body.find("<polyline"); p != std::string::npos; p = body.find("<polyline", p + 1)) {
    ++heads;
  }
  EXPECT_EQ(heads, 2u);  // inform is an answer: open heads
}

}  // namespace
