// Crash-safe persistence of a learner's table(s): two alternating copies.
#include "marca/agents/learning/learner.hpp"

namespace marca::agents::learning {

PersistResult TabularLearner::save(std::string_view) {
  PersistResult r;
  r.message = "not implemented yet";
  return r;
}

PersistResult TabularLearner::load(std::string_view) {
  PersistResult r;
  r.used_default = true;
  install_default();
  r.message = "not implemented yet: using the default table";
  return r;
}

}  // namespace marca::agents::learning
