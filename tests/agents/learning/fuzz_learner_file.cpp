// libFuzzer harness for the learner file checks (load()'s parser): any bytes
// give a verdict with a reason, never a crash, and a valid verdict really
// means a well-formed file of the asked shape.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "marca/agents/learning/nav.hpp"
#include "marca/agents/learning/persistence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace marca::agents::learning;
  const std::span<const std::uint8_t> bytes(data, size);
  for (Algorithm a :
       {Algorithm::kQLearning, Algorithm::kSarsa, Algorithm::kDoubleQ, Algorithm::kUcb}) {
    const std::size_t tables = a == Algorithm::kDoubleQ ? 2 : 1;
    const FileCheck c = check_learner_file(bytes, a, kNavStates, kNavActionCount, tables);
    if (c.valid == !c.reason.empty())
      std::abort();  // a verdict always comes with (or without) a reason
    if (c.valid && size != learner_file_bytes(kNavStates, kNavActionCount, tables)) std::abort();
  }
  return 0;
}
