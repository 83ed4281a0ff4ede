#!/usr/bin/env bash
# Idempotent set-up: installs the MuJoCo 3.17.0 C library from the PyPI wheel into .deps/ (never
# into the system Python) and makes it visible to mujoco-rs's build script (.cargo/config.toml
# points MUJOCO_DYNAMIC_LINK_DIR at .deps/mujoco; binaries find it through an rpath).
# Re-running it is fast: every step checks before it acts.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

MUJOCO_VERSION="3.17.0"
deps="$root/.deps"
lib="$deps/mujoco/libmujoco.so.$MUJOCO_VERSION"
stamp="$deps/.mujoco-$MUJOCO_VERSION.installed"

command -v python3 >/dev/null || { echo "setup: python3 is required" >&2; exit 1; }
command -v cargo >/dev/null || { echo "setup: cargo (Rust) is required" >&2; exit 1; }

if [[ ! -f "$stamp" || ! -f "$lib" ]]; then
  echo "setup: installing mujoco==$MUJOCO_VERSION into .deps/ ..."
  rm -rf "$deps"
  mkdir -p "$deps"
  python3 -m pip install --quiet --disable-pip-version-check --no-warn-script-location --root-user-action=ignore \
    --target "$deps" "mujoco==$MUJOCO_VERSION"
  [[ -f "$lib" ]] || { echo "setup: the wheel did not ship $lib" >&2; exit 1; }
  touch "$stamp"
fi
# mujoco-rs links against a file named exactly libmujoco.so.
ln -sfn "libmujoco.so.$MUJOCO_VERSION" "$deps/mujoco/libmujoco.so"

# The figures (plotters' text through font-kit) need fontconfig and FreeType to build and one
# TrueType font to draw; Debian images usually have them. If not, install them from Debian's
# packages (needs root or sudo); with neither, say exactly what is missing.
fonts_ok() {
  pkg-config --exists fontconfig freetype2 2>/dev/null && fc-list 2>/dev/null | grep -qi "\.ttf"
}
if ! fonts_ok; then
  pkgs="pkg-config libfontconfig1-dev libfreetype-dev fonts-dejavu-core"
  if [[ $(id -u) -eq 0 ]]; then sudo=""; elif command -v sudo >/dev/null; then sudo="sudo"; else
    echo "setup: the plots need Debian's $pkgs; install them (as root) and re-run" >&2; exit 1
  fi
  echo "setup: installing $pkgs (figures need fontconfig, FreeType and a font) ..."
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends $pkgs
  fonts_ok || { echo "setup: fontconfig/FreeType/fonts still missing after apt-get" >&2; exit 1; }
fi
