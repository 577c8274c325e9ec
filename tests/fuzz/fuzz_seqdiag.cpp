// libFuzzer harness for marca::seqdiag: any bytes as an acl.log must parse
// without crashing, every error must name a real line, and the rendered SVG
// must be well-formed XML in valid UTF-8 (aborts otherwise).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "marca/seqdiag/seqdiag.hpp"
#include "xml_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace sd = marca::seqdiag;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::size_t lines = 1;
  for (const char c : text) lines += c == '\n' ? 1u : 0u;

  const sd::Log log = sd::parse_log(text);
  for (const sd::LineError& e : log.errors) {
    if (e.line == 0 || e.line > lines || e.what.empty()) {
      std::fprintf(stderr, "fuzz_seqdiag: error at line %zu of %zu: '%s'\n", e.line, lines,
                   e.what.c_str());
      std::abort();
    }
  }
  sd::Options o;
  o.max_events = 64;  // keeps each run short; the layout does not depend on N
  const std::string svg = sd::render_svg(sd::select(log, o));
  const std::string why = seqdiag_test::xml_error(svg);
  if (!why.empty()) {
    std::fprintf(stderr, "fuzz_seqdiag: SVG not well-formed: %s\n", why.c_str());
    std::abort();
  }
  return 0;
}
