// The MARCA ontology (":ontology marca"): the action and proposition terms a
// CAS agent understands, their checks, builders for them, and the encoding of
// Table 1 formulas (Done(a), Feasible(a), ¬p) as ACL content. docs/cas.md
// lists every term.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "marca/acl/performative.hpp"
#include "marca/acl/term.hpp"
#include "marca/agents/cas/fact.hpp"

namespace marca::agents::cas {

inline constexpr std::string_view kOntology = "marca";
inline constexpr std::string_view kLanguage = "marca-sl";

enum class ActionKind : std::uint8_t {
  kUnknown,
  kGoTo,          // (go-to <place>)           place: "label" or symbol p1
  kFollowPath,    // (follow-path <place>+)
  kOpenDoor,      // (open-door <door>)
  kConfirmRoute,  // (confirm-route <place>+)
  kStop,          // (stop)
  kPlan,          // (plan <goal>)             goal: an action or (at robot <place>)
  kExecutePlan,   // (execute-plan <action>+)
  // Handled by the Sentry's and Plan Sequencer's filters before their bridge
  // (pre_bridge()); known here so that they validate and print.
  kInhibit,       // (inhibit <reflex> [:for (dock|approach <name>)] [:max-s <number>])
  kResume,        // (resume)
};

enum class PropositionKind : std::uint8_t {
  kUnknown,
  kAt,         // (at <who> <place>)
  kPose,       // (pose <place> x_m y_m phi_rad)
  kLabel,      // (label <place> "human words")
  kDoorState,  // (door-state <door> open|closed|locked)
  kEnergy,     // (energy <who> fraction_0_1)
  kRoute,      // (route <place>+)
  kParent,     // (parent <place> <parent-place>): the place hierarchy
  // Sentry -> Plan Sequencer, consumed by the Sequencer's filter (pre_bridge()).
  kAlert,         // (alert <what>)
  kAlertCleared,  // (alert-cleared <what>)
};

struct OntologyCheck {
  bool ok{false};
  std::string_view reason{};  // static text when !ok
};

[[nodiscard]] std::string_view head_of(acl::TermView t) noexcept;
[[nodiscard]] ActionKind action_kind(acl::TermView t) noexcept;
[[nodiscard]] PropositionKind proposition_kind(acl::TermView t) noexcept;
[[nodiscard]] std::string_view to_string(ActionKind k) noexcept;
[[nodiscard]] std::string_view to_string(PropositionKind k) noexcept;
// Terms the ontology knows but that belong to an agent's own message filter
// (Sentry: inhibit; Plan Sequencer: resume, alert, alert-cleared). A CAS
// bridge answers a request/query/inform carrying one with not-understood
// (counted as `pre_bridge_terms`); replies about them (agree, refuse, failure,
// inform (done (resume))) are handled normally at the requester.
[[nodiscard]] bool pre_bridge(ActionKind k) noexcept;
[[nodiscard]] bool pre_bridge(PropositionKind k) noexcept;

// Functional propositions: at most one value per (head, first argument). A
// new belief B_me (pose p1 ...) replaces every older B_me (pose p1 ...) and
// B_me not (pose p1 ...): the SKB stays bounded however often a value is told.
struct FunctionalHead {
  PropositionKind kind;
  std::string_view head;
};
inline constexpr std::array<FunctionalHead, 5> kFunctionalHeads{{
    {PropositionKind::kPose, "pose"},              // (pose <place> x y phi)
    {PropositionKind::kDoorState, "door-state"},  // (door-state <door> <state>)
    {PropositionKind::kEnergy, "energy"},         // (energy <who> <fraction>)
    {PropositionKind::kAt, "at"},                 // (at <who> <place>)
    {PropositionKind::kParent, "parent"},         // (parent <place> <parent>): a tree
}};
[[nodiscard]] bool is_functional(PropositionKind k) noexcept;
// Same head and same first argument (kind and text): (pose p1 1 2 0) and
// (pose p1 3 4 0) share a key, (pose "p1" ...) does not.
[[nodiscard]] bool same_key(acl::TermView a, acl::TermView b) noexcept;
// A query pattern: a proposition with only its head and first argument,
// (pose p1), (at robot): asked with query-ref. A complete proposition is asked
// with query-if.
[[nodiscard]] bool is_query_pattern(acl::TermView t) noexcept;
// Shape check: known head, right number and kinds of arguments.
[[nodiscard]] OntologyCheck check_action(acl::TermView t) noexcept;
[[nodiscard]] OntologyCheck check_proposition(acl::TermView t) noexcept;
// A formula as inform carries it: a proposition, (done a), (feasible a), or
// (not <one of those>).
[[nodiscard]] OntologyCheck check_formula(acl::TermView t) noexcept;
// What a CAS bridge would accept as the content of `p`, without interning
// anything: for tools (sniffers, acl.log notes, codec-level validation).
// request/cancel/agree: an action; refuse/failure: the action or an (eval β),
// alone or as (subject "reason"); inform*: a formula; query-ref/-if: a
// proposition; not-understood: (<performative> "reason"). Terms for the
// Sentry's and Plan Sequencer's filters pass (they are in the ontology).
[[nodiscard]] OntologyCheck check_content(acl::Performative p, acl::TermView content) noexcept;
// A place or door name: a string or a symbol.
[[nodiscard]] bool is_name(acl::TermView t) noexcept;
// Integer or float as double.
[[nodiscard]] std::optional<double> number_of(acl::TermView t) noexcept;

// Builders: each writes one balanced term (usable inside a larger one) and
// returns the writer's sticky status; call finish() on a top-level term.
acl::TermStatus write_go_to(acl::TermWriter& w, std::string_view place, bool as_symbol = false) noexcept;
acl::TermStatus write_open_door(acl::TermWriter& w, std::string_view door) noexcept;
acl::TermStatus write_stop(acl::TermWriter& w) noexcept;
acl::TermStatus write_pose(acl::TermWriter& w, std::string_view place, double x_m, double y_m,
                           double phi_rad, bool place_as_symbol = false) noexcept;
acl::TermStatus write_label(acl::TermWriter& w, std::string_view place, std::string_view words,
                            bool place_as_symbol = true) noexcept;
acl::TermStatus write_door_state(acl::TermWriter& w, std::string_view door,
                                 std::string_view state) noexcept;
acl::TermStatus write_energy(acl::TermWriter& w, std::string_view who, double fraction) noexcept;
// (<head> <place>): the query pattern for a pose or label.
acl::TermStatus write_query(acl::TermWriter& w, std::string_view head, acl::TermView place) noexcept;

// A formula φ of Table 1 without modal prefix: a proposition (kHolds), Done(a)
// or Feasible(a), possibly negated. Encoded as the proposition itself,
// (done a), (feasible a), and (not ...) around any of them.
struct Formula {
  Predicate pred{Predicate::kHolds};
  bool negated{false};
  TermRef term{kNoTerm};
};

acl::TermStatus write_formula(acl::TermWriter& w, const Formula& phi, const TermTable& terms) noexcept;
// Parses content into a formula, interning its argument. nullopt with `reason`
// for anything outside the ontology.
[[nodiscard]] std::optional<Formula> read_formula(acl::TermView content, TermTable& terms,
                                                  std::string_view& reason) noexcept;

}  // namespace marca::agents::cas
