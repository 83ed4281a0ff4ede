#!/usr/bin/env bash
# The main job: set up, build jumpctl with the simulator, and run the end-to-end demo.
# For now the demo is `jumpctl stand` (the A1 holding its home pose under joint PD in MuJoCo).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cargo build --release --locked -p cli --features mujoco
target/release/jumpctl stand --seconds 3
