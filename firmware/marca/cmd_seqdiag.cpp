// marca seqdiag: draws a simulator acl.log as a sequence diagram (SVG, or PNG
// through rsvg-convert): agents as lifelines, messages as arrows, SKB notes.
// Malformed log lines are reported as FILE:LINE: what, counted and skipped.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "marca/seqdiag/seqdiag.hpp"

extern char** environ;

namespace marca::cli {
namespace {

struct SeqdiagOptions {
  std::string file;
  std::string output;
  std::string png;
  std::string from;
  std::string to;
  std::string max_events = "200";
  std::string agents;
  std::vector<std::string> exclude;
};

// Errors printed in full before the summary; the rest are only counted.
constexpr std::size_t kMaxReportedErrors = 50;

bool read_file(const std::string& path, std::string& out, std::string& why) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    why = std::strerror(errno);
    return false;
  }
  char chunk[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(chunk, 1, sizeof chunk, f);
    out.append(chunk, n);
    if (n < sizeof chunk) break;
  }
  const bool ok = std::ferror(f) == 0;
  if (!ok) why = std::strerror(errno);
  std::fclose(f);
  return ok;
}

bool write_file(const std::string& path, std::string_view data, std::string& why) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    why = std::strerror(errno);
    return false;
  }
  const bool wrote = std::fwrite(data.data(), 1, data.size(), f) == data.size();
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) why = std::strerror(wrote ? errno : err);
  return wrote && closed;
}

std::optional<double> parse_seconds(const std::string& s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::optional<std::size_t> parse_count(const std::string& s) {
  std::size_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc{} || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// "a, b,c" -> {a, b, c}; an empty name is an error.
bool parse_agents(const std::string& list, std::vector<std::string>& out) {
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = list.find(',', begin);
    std::string name = list.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    while (!name.empty() && name.front() == ' ') name.erase(name.begin());
    while (!name.empty() && name.back() == ' ') name.pop_back();
    if (name.empty()) return false;
    out.push_back(std::move(name));
    if (comma == std::string::npos) return true;
    begin = comma + 1;
  }
}

std::optional<std::string> find_in_path(const char* program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  std::string_view rest(path);
  while (!rest.empty()) {
    const std::size_t colon = rest.find(':');
    std::string dir(rest.substr(0, colon));
    rest = colon == std::string_view::npos ? std::string_view{} : rest.substr(colon + 1);
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

// rsvg-convert SVG -> PNG, run directly (no shell: paths are never parsed).
bool svg_to_png(const std::string& rsvg, const std::string& svg_path, const std::string& png_path,
                std::string& why) {
  std::vector<std::string> args = {rsvg, "--format", "png", "--background-color", "white",
                                   "--output", png_path, svg_path};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, rsvg.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) {
    why = std::string("cannot start rsvg-convert: ") + std::strerror(rc);
    return false;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      why = std::string("waiting for rsvg-convert: ") + std::strerror(errno);
      return false;
    }
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    why = "rsvg-convert failed (exit status " +
          std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
    return false;
  }
  return true;
}

int usage_error(const std::string& what) {
  std::fprintf(stderr, "marca seqdiag: %s (see marca seqdiag --help)\n", what.c_str());
  return 2;
}

int run_seqdiag(const SeqdiagOptions& opt) {
  seqdiag::Options so;
  if (!opt.from.empty()) {
    so.from_s = parse_seconds(opt.from);
    if (!so.from_s) return usage_error("--from '" + opt.from + "' is not a time in seconds");
  }
  if (!opt.to.empty()) {
    so.to_s = parse_seconds(opt.to);
    if (!so.to_s) return usage_error("--to '" + opt.to + "' is not a time in seconds");
  }
  if (so.from_s && so.to_s && *so.from_s > *so.to_s) {
    return usage_error("--from " + opt.from + " is after --to " + opt.to);
  }
  const std::optional<std::size_t> max_events = parse_count(opt.max_events);
  if (!max_events || *max_events == 0) {
    return usage_error("--max-events '" + opt.max_events + "' is not a count of at least 1");
  }
  so.max_events = *max_events;
  so.exclude = opt.exclude;
  if (!opt.agents.empty() && !parse_agents(opt.agents, so.agents)) {
    return usage_error("--agents '" + opt.agents + "' has an empty name (expected a,b,c)");
  }
  std::optional<std::string> rsvg;
  if (!opt.png.empty()) {
    rsvg = find_in_path("rsvg-convert");
    if (!rsvg) {
      std::fprintf(stderr,
                   "marca seqdiag: --png needs rsvg-convert on PATH (Debian package "
                   "librsvg2-bin); write SVG with -o instead\n");
      return 1;
    }
  }

  std::string text;
  std::string why;
  if (!read_file(opt.file, text, why)) {
    std::fprintf(stderr, "marca seqdiag: cannot read '%s': %s\n", opt.file.c_str(), why.c_str());
    return 1;
  }
  const seqdiag::Log log = seqdiag::parse_log(text);
  for (std::size_t i = 0; i < log.errors.size() && i < kMaxReportedErrors; ++i) {
    std::fprintf(stderr, "%s:%zu: %s\n", opt.file.c_str(), log.errors[i].line,
                 log.errors[i].what.c_str());
  }
  if (log.errors.size() > kMaxReportedErrors) {
    std::fprintf(stderr, "%s: ... and %zu more malformed lines\n", opt.file.c_str(),
                 log.errors.size() - kMaxReportedErrors);
  }

  const std::size_t slash = opt.file.find_last_of('/');
  so.title = slash == std::string::npos ? opt.file : opt.file.substr(slash + 1);
  const seqdiag::Diagram d = seqdiag::select(log, so);
  for (const std::string& a : d.absent_agents) {
    std::fprintf(stderr, "marca seqdiag: warning: agent '%s' (--agents) has no event in the selection\n",
                 a.c_str());
  }
  const std::string svg = seqdiag::render_svg(d);

  // Where the status line goes: stdout unless the picture itself does.
  const bool svg_to_stdout = opt.output == "-" || (opt.output.empty() && opt.png.empty());
  std::FILE* status = svg_to_stdout ? stderr : stdout;
  if (svg_to_stdout) {
    if (std::fwrite(svg.data(), 1, svg.size(), stdout) != svg.size() || std::fflush(stdout) != 0) {
      std::fprintf(stderr, "marca seqdiag: write error on stdout\n");
      return 1;
    }
  } else if (!opt.output.empty()) {
    if (!write_file(opt.output, svg, why)) {
      std::fprintf(stderr, "marca seqdiag: cannot write '%s': %s\n", opt.output.c_str(), why.c_str());
      return 1;
    }
  }
  if (rsvg) {
    // rsvg-convert reads a file: the -o one, or a temporary copy.
    std::string svg_path = svg_to_stdout || opt.output.empty() ? std::string{} : opt.output;
    std::string temp;
    if (svg_path.empty()) {
      char tmpl[] = "/tmp/marca-seqdiag-XXXXXX.svg";
      const int fd = ::mkstemps(tmpl, 4);
      if (fd < 0) {
        std::fprintf(stderr, "marca seqdiag: cannot create a temporary file: %s\n", std::strerror(errno));
        return 1;
      }
      ::close(fd);
      temp = tmpl;
      svg_path = temp;
      if (!write_file(temp, svg, why)) {
        std::fprintf(stderr, "marca seqdiag: cannot write '%s': %s\n", temp.c_str(), why.c_str());
        std::remove(temp.c_str());
        return 1;
      }
    }
    const bool ok = svg_to_png(*rsvg, svg_path, opt.png, why);
    if (!temp.empty()) std::remove(temp.c_str());
    if (!ok) {
      std::fprintf(stderr, "marca seqdiag: cannot write '%s': %s\n", opt.png.c_str(), why.c_str());
      return 1;
    }
  }

  std::string where;
  if (!svg_to_stdout && !opt.output.empty()) where += " -> " + opt.output;
  if (!opt.png.empty()) where += " -> " + opt.png;
  std::fprintf(status, "marca seqdiag: %zu messages, %zu SKB notes on %zu lifelines%s\n",
               d.messages(), d.notes(), d.lifelines.size(), where.c_str());
  if (d.truncated_events > 0) {
    std::fprintf(status,
                 "marca seqdiag: truncated to the first %zu of %zu events (--max-events); "
                 "use --from/--to or a larger --max-events\n",
                 d.events.size(), d.selected_events);
  }
  std::fprintf(status, "marca seqdiag: %zu malformed lines skipped\n", log.errors.size());
  if (d.messages() == 0) {
    std::fprintf(stderr, "marca seqdiag: no message to draw in '%s'%s\n", opt.file.c_str(),
                 log.messages() > 0 ? " with these --from/--to/--agents" : "");
    return 1;
  }
  return 0;
}

}  // namespace

void add_seqdiag_command(CLI::App& app, Context& ctx) {
  auto opt = std::make_shared<SeqdiagOptions>();
  auto* sub = app.add_subcommand(
      "seqdiag",
      "Draw a simulator acl.log as a sequence diagram (the paper's Figure 8).\n"
      "Agents are lifelines, messages arrows labelled with the performative and\n"
      "the shortened content, '; <agent> <text>' lines SKB notes; time runs down.\n"
      "Malformed lines are reported as FILE:LINE: what, and skipped.\n"
      "Exit status: 0 at least one message drawn, 1 nothing drawn or I/O error,\n"
      "2 bad option value.");
  sub->add_option("ACL_LOG", opt->file, "The acl.log of a run (marca sim writes one)")->required();
  sub->add_option("-o,--output", opt->output,
                  "SVG file to write ('-': stdout; the default unless --png is given)");
  sub->add_option("--png", opt->png, "Also write a PNG (needs rsvg-convert, package librsvg2-bin)");
  sub->add_option("--from", opt->from, "Only events at or after this time [s]");
  sub->add_option("--to", opt->to, "Only events at or before this time [s]");
  sub->add_option("--max-events", opt->max_events,
                  "Draw at most the first N events of the window (default 200)");
  sub->add_option("--exclude", opt->exclude,
                  "Drop events whose text contains this (repeatable), e.g. --exclude '(pose robot'");
  sub->add_option("--agents", opt->agents,
                  "Lifelines in this order, and only these: a,b,c (default: all, in order of "
                  "first appearance)");
  sub->footer(
      "Examples:\n"
      "  $ marca seqdiag out/sim-default/acl.log -o acl.svg\n"
      "  $ marca seqdiag acl.log --from 10 --to 20 --agents agenda,planner,plan-sequencer,"
      "navigational --png cancel.png\n"
      "See docs/seqdiag.md for the log format and how to read the picture.");
  sub->callback([opt, &ctx] { ctx.exit_code = run_seqdiag(*opt); });
}

}  // namespace marca::cli
