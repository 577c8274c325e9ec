// libFuzzer harness for the shard-file reader of `marca experiment merge`:
// any bytes as a shard file must give a result or an error, never a crash;
// a shard that loads must survive write -> read and results.json building.
// Also the --shard and --fig7-states argument parsers on the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "marca/experiment/config.hpp"
#include "marca/experiment/experiment.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::string err;
  marca::experiment::Shard shard;
  (void)marca::experiment::parse_shard(text, shard, err);
  std::array<marca::experiment::NavState, 2> states{};
  (void)marca::experiment::parse_fig7_states(text, states, err);

  const nlohmann::json j = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded()) return 0;
  marca::experiment::ShardFile s;
  if (!marca::experiment::shard_from_json(j, s, err)) return 0;
  marca::experiment::ShardFile back;
  if (!marca::experiment::shard_from_json(marca::experiment::shard_to_json(s), back, err)) __builtin_trap();
  if (marca::experiment::shard_to_json(back) != marca::experiment::shard_to_json(s)) __builtin_trap();
  nlohmann::json results;
  (void)marca::experiment::build_results({back}, results, err);
  return 0;
}
