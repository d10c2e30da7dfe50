#!/usr/bin/env bash
# The main job of nsr-bullet: installs missing Debian packages, builds (Release), trains
# experiments/quickstart.yaml (FetchReach with NSR, about a minute on two cores) into
# runs/quickstart/seed0/ (with an evaluation video) and plots its success rate, then prints
# where everything is. Run again,
# it continues an interrupted run from its checkpoint, or only re-plots a finished one; nothing
# already written is lost.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/install_dependencies.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"

nsr=./build/experiments/nsr
run=runs/quickstart/seed0
if [[ -e "${run}/finished" ]]; then
  echo "main job: ${run} is already trained (delete it to train again)"
elif [[ -e "${run}/checkpoint.ckpt" ]]; then
  "${nsr}" train --resume "${run}"
else
  "${nsr}" train experiments/quickstart.yaml
fi
"${nsr}" plot "${run}" --out "${run}/success_rate.png"
"${nsr}" eval "${run}/checkpoint.ckpt" --episodes 50

echo "main job: progress     ${run}/progress.csv"
echo "main job: plot         ${run}/success_rate.png (and success_rate_time.png, the tables .csv)"
echo "main job: TensorBoard  ${run}/tensorboard/  (tensorboard --logdir ${run})"
echo "main job: checkpoint   ${run}/checkpoint.ckpt"
for video in "${run}"/videos/*.mp4; do
  [[ -e "${video}" ]] && echo "main job: video        ${video}"
done
