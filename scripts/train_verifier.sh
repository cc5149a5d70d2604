#!/usr/bin/env bash
# Trains the learned crop verifier from the labels in tests/data/labels/crops.jsonl and the material in
# ../shared (re-cut at training time; nothing of it is stored), exports models/crop_verifier/ and, with
# --folds, the leave-one-clip-out fold models that tools/crop_verifier/cv.py evaluates.
# Reproducible from --seed (default 1). About 5 minutes on 2 cores without --folds, 20 with.
#   bash scripts/train_verifier.sh [--folds] [--seed N] [--epochs N] [--out DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
missing=()
for p in python3-torch python3-torchvision python3-opencv libopenblas0-pthread; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "train_verifier: installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
[[ -d ../shared/data/clips ]] || { echo "train_verifier: ../shared/data/clips is needed to cut the crops" >&2; exit 2; }
cmake --preset release >/dev/null
cmake --build --preset release --target workzone
exec /usr/bin/python3 tools/crop_verifier/train.py --workzone build/release/bin/workzone "$@"
