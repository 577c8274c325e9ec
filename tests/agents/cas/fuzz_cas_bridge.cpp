// libFuzzer harness for the Semantic Bridge: arbitrary bytes are parsed as
// SC00070 messages; whatever parses is checked with check_content() and
// delivered to a CAS agent (sender forced to a known peer). The agent must
// never crash, and after every step its SKB must name only live terms, stay
// within its capacities, and its journal must count up by one per change
// (aborts on any violation).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string_view>

#include "marca/acl/bus.hpp"
#include "marca/acl/codec.hpp"
#include "marca/agents/cas/agent.hpp"

namespace {

using namespace marca;
using Bus = acl::AclBus<4, 1, 8, 8>;

[[noreturn]] void violated(const char* what) {
  std::fprintf(stderr, "fuzz_cas_bridge: %s\n", what);
  std::abort();
}

struct Rig {
  Bus bus;
  agents::cas::BusPort<Bus> port{bus};
  acl::AgentId peer_id = *bus.add_agent("peer", 0);
  acl::AgentId victim_id = *bus.add_agent("victim", 0);
  agents::cas::CasAgent peer{port, peer_id};
  agents::cas::CasAgent victim{port, victim_id};
  Rig() {
    (void)victim.add_capability("open-door");
    (void)victim.add_capability("go-to");
    (void)victim.add_evaluation("pose");
    (void)victim.add_evaluation("door-state");
    (void)victim.believe_capable(peer_id, "plan");
    (void)victim.believe_capable(peer_id, "label", true);
    bus.seal();
  }
};

void check(const agents::cas::CasAgent& a) {
  const agents::cas::Skb& skb = a.skb();
  if (skb.size() > agents::cas::Skb::capacity()) violated("SKB over capacity");
  for (std::size_t k = 0; k < skb.size(); ++k) {
    const agents::cas::Fact& f = skb.at(k);
    if (!skb.terms().live(f.term) || skb.terms().refs(f.term) == 0) violated("fact names a dead term");
    if (f.depth == 0 || f.depth > agents::cas::kMaxModalDepth) violated("bad modal depth");
  }
  const agents::cas::SkbJournal& j = skb.journal();
  if (j.size() > agents::cas::SkbJournal::capacity()) violated("journal over capacity");
  for (std::uint64_t s = j.first_seq(); s <= j.last_seq(); ++s) {
    const agents::cas::JournalEntry* e = j.find(s);
    if (e == nullptr || e->seq != s) violated("journal sequence has a hole");
    std::array<char, 96> line{};
    if (agents::cas::format_journal_entry(*e, line.data(), line.size()) > line.size()) {
      violated("journal line overflowed");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static auto rig = std::make_unique<Rig>();
  static auto dir = std::make_unique<acl::AgentDirectory>();
  static auto msg = std::make_unique<acl::AclMessage>();
  static std::int64_t now_ms = 1'780'000'000'000;
  dir->clear();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::size_t offset = 0;
  for (int guard = 0; guard < 16 && offset < size; ++guard) {
    const acl::ParseResult r = acl::parse_message(text.substr(offset), *dir, *msg);
    if (r.status != acl::ParseStatus::kOk || r.consumed == 0) break;
    offset += r.consumed;
    const agents::cas::OntologyCheck c = agents::cas::check_content(msg->performative, msg->content.root());
    if (!c.ok && c.reason.empty()) violated("a refused content without a reason");
    msg->sender = rig->peer_id;
    msg->receivers.clear();
    (void)msg->receivers.add(rig->victim_id);
    (void)rig->bus.send(*msg);
    rig->victim.step(now_ms);
    rig->peer.step(now_ms);
    now_ms += 10;
    check(rig->victim);
    check(rig->peer);
  }
  return 0;
}
