#!/usr/bin/env bash
# The full learning experiment (docs/experiment.md, "Status"): every
# measured seed's learner starts from a table pretrained in simulation on its
# own seed (the shipped one, or a new one with --fresh), trains and is
# evaluated beside the intuitive rule, in one shard per core, and the shards
# merge into results.json and the figures. Builds `marca` first if it is not
# there.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: toolchain/experiment.sh [--out DIR] [--shards M] [--policies LIST] [--seeds K]
                               [--pretrain-episodes N] [--fresh]

  --out DIR               results, shards and the pretrained table (default out/experiment-full)
  --shards M              processes, one per core (default: nproc)
  --policies LIST         measured policies (default q-learning,intuitive)
  --seeds K               measured seeds from 11 (default 30)
  --pretrain-episodes N   episodes of the pretraining run on seed 100 (default 400)
  --fresh                 pretrain a table first (into DIR/pretrain) instead of the shipped one

The protocol: every learner starts from the table shipped in
sim/tables/pretrained; each of seeds 11..10+K gets 26 training and 4
evaluation episodes (90 s limit) per policy. About 30 minutes on two cores.
With --fresh the table is made first, as the shipped one was: one Q-learning
learner (cost-to-go reward, epsilon 0.3 throughout) drives N episodes of seed
100's variants (about 13 minutes).
EOF
}

cd "$(dirname "$0")/.."
OUT=out/experiment-full
SHARDS=$(nproc)
POLICIES=q-learning,intuitive
SEEDS=30
PRE_EPISODES=400
FRESH=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT=${2:?--out needs a folder}; shift 2 ;;
    --shards) SHARDS=${2:?--shards needs a count}; shift 2 ;;
    --policies) POLICIES=${2:?--policies needs a list}; shift 2 ;;
    --seeds) SEEDS=${2:?--seeds needs a count}; shift 2 ;;
    --pretrain-episodes) PRE_EPISODES=${2:?--pretrain-episodes needs a count}; shift 2 ;;
    --fresh) FRESH=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "toolchain/experiment.sh: unknown argument '$1' (--help lists them)" >&2; exit 2 ;;
  esac
done
for n in "$SHARDS" "$SEEDS" "$PRE_EPISODES"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "toolchain/experiment.sh: '$n' is not a positive whole number" >&2; exit 2; }
done

MARCA=build/default/bin/marca
if [[ ! -x "$MARCA" ]]; then
  bash toolchain/setup.sh
  cmake --preset default >/dev/null
  cmake --build --preset default --target marca -j "$(nproc)"
fi

mkdir -p "$OUT"
TABLE=sim/tables/pretrained
if [[ "$FRESH" == 1 ]]; then
  TABLE="$OUT/pretrain/seed-100"
  echo "== pretraining: $PRE_EPISODES episodes of seed 100 into $TABLE (log: $OUT/pretrain.log)"
  "$MARCA" experiment --policies q-learning --seeds 1 --first-seed 100 --episodes "$PRE_EPISODES" \
    --eval-episodes 0 --max-episode-s 90 --learner-set epsilon0=0.3 --learner-set epsilon_min=0.3 \
    --learner-set epsilon_decay=1 --save-tables "$OUT/pretrain" --out "$OUT/pretrain-run" --no-plot \
    2> >(tee "$OUT/pretrain.log" >&2)
  if cmp -s "$TABLE/q-learning.a" sim/tables/pretrained/q-learning.a; then
    echo "== the new table is byte for byte the shipped one (sim/tables/pretrained)"
  else
    echo "== the new table differs from the shipped one (sim/tables/pretrained): measuring with the new one"
  fi
else
  echo "== the learners start from the shipped table in $TABLE (--fresh pretrains a new one)"
fi

echo "== measuring: seeds 11..$((10 + SEEDS)), $POLICIES, $SHARDS shards"
pids=()
for ((i = 0; i < SHARDS; ++i)); do
  "$MARCA" experiment --episodes 26 --eval-episodes 4 --seeds "$SEEDS" --first-seed 11 --max-episode-s 90 \
    --policies "$POLICIES" --warm-start "$TABLE" --shard "$i/$SHARDS" --out "$OUT/shard-$i" --no-plot \
    $([[ $i -gt 0 ]] && echo --quiet) &
  pids+=($!)
done
status=0
for p in "${pids[@]}"; do wait "$p" || status=1; done
if [[ $status -ne 0 ]]; then
  echo "toolchain/experiment.sh: a shard failed (its message is above)" >&2
  exit 1
fi
dirs=()
for ((i = 0; i < SHARDS; ++i)); do dirs+=("$OUT/shard-$i"); done
"$MARCA" experiment merge "${dirs[@]}" --out "$OUT"
