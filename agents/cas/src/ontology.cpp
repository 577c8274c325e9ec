// MARCA ontology checks, builders and formula encoding.
#include "marca/agents/cas/ontology.hpp"

namespace marca::agents::cas {

using acl::TermKind;
using acl::TermStatus;
using acl::TermView;
using acl::TermWriter;

std::string_view head_of(TermView t) noexcept {
  if (!t.is_list()) return {};
  const TermView h = t.first_child();
  return h.valid() && h.kind() == TermKind::kSymbol ? h.text() : std::string_view{};
}

ActionKind action_kind(TermView t) noexcept {
  const std::string_view h = head_of(t);
  if (h == "go-to") return ActionKind::kGoTo;
  if (h == "follow-path") return ActionKind::kFollowPath;
  if (h == "open-door") return ActionKind::kOpenDoor;
  if (h == "confirm-route") return ActionKind::kConfirmRoute;
  if (h == "stop") return ActionKind::kStop;
  if (h == "plan") return ActionKind::kPlan;
  if (h == "execute-plan") return ActionKind::kExecutePlan;
  if (h == "inhibit") return ActionKind::kInhibit;
  if (h == "resume") return ActionKind::kResume;
  return ActionKind::kUnknown;
}

std::string_view to_string(ActionKind k) noexcept {
  switch (k) {
    case ActionKind::kUnknown: return "unknown";
    case ActionKind::kGoTo: return "go-to";
    case ActionKind::kFollowPath: return "follow-path";
    case ActionKind::kOpenDoor: return "open-door";
    case ActionKind::kConfirmRoute: return "confirm-route";
    case ActionKind::kStop: return "stop";
    case ActionKind::kPlan: return "plan";
    case ActionKind::kExecutePlan: return "execute-plan";
    case ActionKind::kInhibit: return "inhibit";
    case ActionKind::kResume: return "resume";
  }
  return "?";
}

std::string_view to_string(PropositionKind k) noexcept {
  switch (k) {
    case PropositionKind::kUnknown: return "unknown";
    case PropositionKind::kAt: return "at";
    case PropositionKind::kPose: return "pose";
    case PropositionKind::kLabel: return "label";
    case PropositionKind::kDoorState: return "door-state";
    case PropositionKind::kEnergy: return "energy";
    case PropositionKind::kRoute: return "route";
    case PropositionKind::kParent: return "parent";
    case PropositionKind::kAlert: return "alert";
    case PropositionKind::kAlertCleared: return "alert-cleared";
  }
  return "?";
}

bool pre_bridge(ActionKind k) noexcept { return k == ActionKind::kInhibit || k == ActionKind::kResume; }

bool pre_bridge(PropositionKind k) noexcept {
  return k == PropositionKind::kAlert || k == PropositionKind::kAlertCleared;
}

bool is_functional(PropositionKind k) noexcept {
  for (const FunctionalHead& f : kFunctionalHeads) {
    if (f.kind == k) return true;
  }
  return false;
}

bool same_key(TermView a, TermView b) noexcept {
  if (!a.is_list() || !b.is_list() || a.size() < 2 || b.size() < 2) return false;
  if (head_of(a).empty() || head_of(a) != head_of(b)) return false;
  const TermView ka = a.child(1);
  const TermView kb = b.child(1);
  return ka.kind() == kb.kind() && ka.text() == kb.text() && !ka.text().empty();
}

bool is_query_pattern(TermView t) noexcept {
  const PropositionKind k = proposition_kind(t);
  return k != PropositionKind::kUnknown && k != PropositionKind::kRoute && t.size() == 2;
}

PropositionKind proposition_kind(TermView t) noexcept {
  const std::string_view h = head_of(t);
  if (h == "at") return PropositionKind::kAt;
  if (h == "pose") return PropositionKind::kPose;
  if (h == "label") return PropositionKind::kLabel;
  if (h == "door-state") return PropositionKind::kDoorState;
  if (h == "energy") return PropositionKind::kEnergy;
  if (h == "route") return PropositionKind::kRoute;
  if (h == "parent") return PropositionKind::kParent;
  if (h == "alert") return PropositionKind::kAlert;
  if (h == "alert-cleared") return PropositionKind::kAlertCleared;
  return PropositionKind::kUnknown;
}

bool is_name(TermView t) noexcept {
  return t.valid() && (t.kind() == TermKind::kString || t.kind() == TermKind::kSymbol) &&
         !t.text().empty();
}

std::optional<double> number_of(TermView t) noexcept {
  if (!t.valid()) return std::nullopt;
  if (t.kind() == TermKind::kFloat) return t.real();
  if (t.kind() == TermKind::kInteger) return static_cast<double>(t.integer());
  return std::nullopt;
}

namespace {

constexpr OntologyCheck kOk{true, {}};

OntologyCheck fail(std::string_view why) noexcept { return OntologyCheck{false, why}; }

// Every argument after the head is a name; at least `min` of them.
OntologyCheck names_only(TermView t, std::size_t min, std::string_view why) noexcept {
  if (t.size() < min + 1) return fail(why);
  for (TermView c = t.first_child().next(); c.valid(); c = c.next()) {
    if (!is_name(c)) return fail(why);
  }
  return kOk;
}

// (inhibit <reflex> [:for (dock|approach <name>)] [:max-s <number>]), each
// keyword at most once; the Sentry's parser (agents/sentry) reads the same.
OntologyCheck check_inhibit(TermView t) noexcept {
  const TermView what = t.child(1);
  if (!what.valid() || what.kind() != TermKind::kSymbol) return fail("inhibit takes a reflex name");
  bool seen_for = false;
  bool seen_max = false;
  // Bounded by the term's length: each pass consumes a keyword and its value.
  for (TermView k = what.next(); k.valid(); k = k.next()) {
    const TermView v = k.next();
    if (k.kind() != TermKind::kSymbol || !v.valid()) return fail("inhibit: keyword without value");
    if (k.text() == ":for" && !seen_for) {
      const std::string_view h = head_of(v);
      if ((h != "dock" && h != "approach") || v.size() != 2 || !is_name(v.child(1))) {
        return fail("inhibit: :for takes (dock <name>) or (approach <name>)");
      }
      seen_for = true;
    } else if (k.text() == ":max-s" && !seen_max) {
      const auto s = number_of(v);
      if (!s || *s < 0.0) return fail("inhibit: :max-s takes a number >= 0");
      seen_max = true;
    } else {
      return fail("inhibit: unknown or repeated keyword");
    }
    k = v;
  }
  return kOk;
}

}  // namespace

OntologyCheck check_action(TermView t) noexcept {
  if (!t.is_list()) return fail("action is not a list");
  switch (action_kind(t)) {
    case ActionKind::kUnknown: return fail("unknown action");
    case ActionKind::kGoTo:
      return t.size() == 2 && is_name(t.child(1)) ? kOk : fail("go-to takes one place");
    case ActionKind::kFollowPath: return names_only(t, 1, "follow-path takes places");
    case ActionKind::kOpenDoor:
      return t.size() == 2 && is_name(t.child(1)) ? kOk : fail("open-door takes one door");
    case ActionKind::kConfirmRoute: return names_only(t, 1, "confirm-route takes places");
    case ActionKind::kStop: return t.size() == 1 ? kOk : fail("stop takes no argument");
    case ActionKind::kResume: return t.size() == 1 ? kOk : fail("resume takes no argument");
    case ActionKind::kInhibit: return check_inhibit(t);
    case ActionKind::kPlan: {
      if (t.size() != 2) return fail("plan takes one goal");
      const TermView g = t.child(1);
      if (proposition_kind(g) == PropositionKind::kAt) return check_proposition(g);
      return check_action(g).ok && !pre_bridge(action_kind(g))
                 ? kOk
                 : fail("plan goal is not an action or (at ...)");
    }
    case ActionKind::kExecutePlan: {
      if (t.size() < 2) return fail("execute-plan takes actions");
      for (TermView c = t.first_child().next(); c.valid(); c = c.next()) {
        // Plans are flat lists of elementary actions: no nested plans.
        const ActionKind k = action_kind(c);
        if (k == ActionKind::kPlan || k == ActionKind::kExecutePlan || pre_bridge(k) ||
            !check_action(c).ok) {
          return fail("execute-plan step is not an elementary action");
        }
      }
      return kOk;
    }
  }
  return fail("unknown action");
}

OntologyCheck check_proposition(TermView t) noexcept {
  if (!t.is_list()) return fail("proposition is not a list");
  switch (proposition_kind(t)) {
    case PropositionKind::kUnknown: return fail("unknown proposition");
    case PropositionKind::kAt:
      if (t.size() == 2 && is_name(t.child(1))) return kOk;  // query pattern (at robot)
      return t.size() == 3 && is_name(t.child(1)) && is_name(t.child(2))
                 ? kOk
                 : fail("at takes who and place");
    case PropositionKind::kParent:
      if (t.size() == 2 && is_name(t.child(1))) return kOk;  // query pattern (parent p1)
      return t.size() == 3 && is_name(t.child(1)) && is_name(t.child(2))
                 ? kOk
                 : fail("parent takes place and parent place");
    case PropositionKind::kAlert:
    case PropositionKind::kAlertCleared:
      return t.size() == 2 && t.child(1).kind() == TermKind::kSymbol && !t.child(1).text().empty()
                 ? kOk
                 : fail("alert takes one alert name");
    case PropositionKind::kPose:
      if (t.size() == 2 && is_name(t.child(1))) return kOk;  // query pattern
      return t.size() == 5 && is_name(t.child(1)) && number_of(t.child(2)) &&
                     number_of(t.child(3)) && number_of(t.child(4))
                 ? kOk
                 : fail("pose takes place x_m y_m phi_rad");
    case PropositionKind::kLabel:
      if (t.size() == 2 && is_name(t.child(1))) return kOk;
      return t.size() == 3 && is_name(t.child(1)) && t.child(2).kind() == TermKind::kString
                 ? kOk
                 : fail("label takes place \"words\"");
    case PropositionKind::kDoorState:
      if (t.size() == 2 && is_name(t.child(1))) return kOk;
      if (t.size() != 3 || !is_name(t.child(1))) return fail("door-state takes door state");
      return t.child(2).is_symbol("open") || t.child(2).is_symbol("closed") ||
                     t.child(2).is_symbol("locked")
                 ? kOk
                 : fail("door state is open, closed or locked");
    case PropositionKind::kEnergy: {
      if (t.size() == 2 && is_name(t.child(1))) return kOk;
      const auto v = number_of(t.child(2));
      return t.size() == 3 && is_name(t.child(1)) && v && *v >= 0.0 && *v <= 1.0
                 ? kOk
                 : fail("energy takes who and a fraction 0..1");
    }
    case PropositionKind::kRoute: return names_only(t, 1, "route takes places");
  }
  return fail("unknown proposition");
}

OntologyCheck check_formula(TermView t) noexcept {
  if (head_of(t) == "not") {
    if (t.size() != 2) return fail("not takes one formula");
    t = t.child(1);
  }
  const std::string_view h = head_of(t);
  if (h == "done" || h == "feasible") {
    return t.size() == 2 && check_action(t.child(1)).ok ? kOk
                                                         : fail("done/feasible takes one known action");
  }
  return check_proposition(t);
}

OntologyCheck check_content(acl::Performative p, TermView content) noexcept {
  using acl::Performative;
  if (!content.valid()) return fail("empty content");
  switch (p) {
    case Performative::kRequest:
    case Performative::kCancel:
    case Performative::kAgree: return check_action(content);
    case Performative::kRefuse:
    case Performative::kFailure: {
      TermView subject = content;
      if (content.is_list() && content.first_child().is_list()) {
        subject = content.first_child();
        const TermView why = subject.next();
        if (why.valid() && (why.kind() != TermKind::kString || why.next().valid())) {
          return fail("the reason is one string after the subject");
        }
      }
      if (head_of(subject) == "eval") {
        return subject.size() == 2 && check_proposition(subject.child(1)).ok
                   ? kOk
                   : fail("eval takes one ontology proposition");
      }
      return check_action(subject);
    }
    case Performative::kInform:
    case Performative::kInformIf:
    case Performative::kInformRef: return check_formula(content);
    case Performative::kQueryIf:
    case Performative::kQueryRef: return check_proposition(content);
    case Performative::kNotUnderstood:
      return content.is_list() && content.size() == 2 && content.child(0).kind() == TermKind::kSymbol &&
                     acl::parse_performative(content.child(0).text()).has_value() &&
                     content.child(1).kind() == TermKind::kString
                 ? kOk
                 : fail("not-understood takes (performative \"reason\")");
    default: return fail("performative outside the MARCA vocabulary");
  }
}

namespace {

TermStatus name(TermWriter& w, std::string_view n, bool as_symbol) noexcept {
  return as_symbol ? w.symbol(n) : w.string(n);
}

// Builders close their own list but do not finish(): they compose inside
// larger terms (a refuse's ((go-to p1) "reason")).
TermStatus close_finish(TermWriter& w) noexcept {
  (void)w.close();
  return w.status();
}

}  // namespace

TermStatus write_go_to(TermWriter& w, std::string_view place, bool as_symbol) noexcept {
  (void)w.open();
  (void)w.symbol("go-to");
  (void)name(w, place, as_symbol);
  return close_finish(w);
}

TermStatus write_open_door(TermWriter& w, std::string_view door) noexcept {
  (void)w.open();
  (void)w.symbol("open-door");
  (void)w.string(door);
  return close_finish(w);
}

TermStatus write_stop(TermWriter& w) noexcept {
  (void)w.open();
  (void)w.symbol("stop");
  return close_finish(w);
}

TermStatus write_pose(TermWriter& w, std::string_view place, double x_m, double y_m, double phi_rad,
                      bool place_as_symbol) noexcept {
  (void)w.open();
  (void)w.symbol("pose");
  (void)name(w, place, place_as_symbol);
  (void)w.real(x_m);
  (void)w.real(y_m);
  (void)w.real(phi_rad);
  return close_finish(w);
}

TermStatus write_label(TermWriter& w, std::string_view place, std::string_view words,
                       bool place_as_symbol) noexcept {
  (void)w.open();
  (void)w.symbol("label");
  (void)name(w, place, place_as_symbol);
  (void)w.string(words);
  return close_finish(w);
}

TermStatus write_door_state(TermWriter& w, std::string_view door, std::string_view state) noexcept {
  (void)w.open();
  (void)w.symbol("door-state");
  (void)w.string(door);
  (void)w.symbol(state);
  return close_finish(w);
}

TermStatus write_energy(TermWriter& w, std::string_view who, double fraction) noexcept {
  (void)w.open();
  (void)w.symbol("energy");
  (void)w.symbol(who);
  (void)w.real(fraction);
  return close_finish(w);
}

TermStatus write_query(TermWriter& w, std::string_view head, TermView place) noexcept {
  (void)w.open();
  (void)w.symbol(head);
  (void)copy_term(place, w);
  return close_finish(w);
}

TermStatus write_formula(TermWriter& w, const Formula& phi, const TermTable& terms) noexcept {
  const TermView arg = terms.view(phi.term);
  if (!arg.valid()) return TermStatus::kUnclosed;
  if (phi.negated) {
    (void)w.open();
    (void)w.symbol("not");
  }
  switch (phi.pred) {
    case Predicate::kHolds: (void)copy_term(arg, w); break;
    case Predicate::kDone:
    case Predicate::kFeasible:
      (void)w.open();
      (void)w.symbol(phi.pred == Predicate::kDone ? "done" : "feasible");
      (void)copy_term(arg, w);
      (void)w.close();
      break;
    case Predicate::kAgent: return TermStatus::kInvalidSymbol;  // not informed about
  }
  if (phi.negated) (void)w.close();
  return w.finish();
}

std::optional<Formula> read_formula(TermView content, TermTable& terms,
                                    std::string_view& reason) noexcept {
  Formula phi;
  TermView t = content;
  if (head_of(t) == "not") {
    if (t.size() != 2) {
      reason = "not takes one formula";
      return std::nullopt;
    }
    phi.negated = true;
    t = t.child(1);
  }
  const std::string_view h = head_of(t);
  TermView arg = t;
  if (h == "done" || h == "feasible") {
    if (t.size() != 2 || !check_action(t.child(1)).ok) {
      reason = "done/feasible takes one known action";
      return std::nullopt;
    }
    phi.pred = h == "done" ? Predicate::kDone : Predicate::kFeasible;
    arg = t.child(1);
  } else {
    const OntologyCheck c = check_proposition(t);
    if (!c.ok) {
      reason = c.reason;
      return std::nullopt;
    }
    phi.pred = Predicate::kHolds;
  }
  TermStatusCode st{};
  phi.term = terms.intern(arg, &st);
  if (phi.term == kNoTerm) {
    reason = st == TermStatusCode::kTableFull ? "SKB term table full" : "term too large";
    return std::nullopt;
  }
  return phi;
}

}  // namespace marca::agents::cas
