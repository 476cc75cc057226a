#!/usr/bin/env bash
# Idempotent set-up for a fresh machine: Chromium, the wasm32 target, the wasm-bindgen CLI
# matching wasm/Cargo.lock, and node_modules. Each step is skipped when already satisfied,
# so a warm run is silent and takes well under a second.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

fail() { echo "bootstrap: $*" >&2; exit 1; }
step() { echo "bootstrap: $*" >&2; }

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

ensure_chromium() {
  [ -x /usr/bin/chromium ] && return 0
  step "installing Debian chromium (for Playwright)"
  as_root apt-get update -qq || fail "apt-get update failed"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium \
    >/dev/null || fail "apt-get install chromium failed"
  [ -x /usr/bin/chromium ] || fail "chromium installed but /usr/bin/chromium is missing"
}

ensure_wasm_target() {
  command -v rustup >/dev/null || fail "rustup not found; install Rust via rustup first"
  rustup target list --installed | grep -qx wasm32-unknown-unknown && return 0
  step "adding rustup target wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || fail "rustup target add wasm32-unknown-unknown failed"
}

# The CLI must be exactly the version of the wasm-bindgen crate in the lock file, or the
# generated JS glue and the compiled module disagree at load time.
locked_wasm_bindgen_version() {
  awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' wasm/Cargo.lock
}

ensure_wasm_bindgen_cli() {
  local want have
  want="$(locked_wasm_bindgen_version)"
  [ -n "$want" ] || fail "could not read the wasm-bindgen version from wasm/Cargo.lock"
  have="$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)"
  [ "$have" = "$want" ] && return 0
  step "installing wasm-bindgen-cli $want (found '${have:-none}'; takes ~5 min on 2 cores)"
  # No --locked: a TLS crate pinned in the CLI's own lock file is missing from the registry mirror.
  cargo install wasm-bindgen-cli --version "$want" --quiet --force \
    || fail "cargo install wasm-bindgen-cli --version $want failed"
}

ensure_node_modules() {
  command -v npm >/dev/null || fail "npm not found; install Node 20+ first"
  if [ -f node_modules/.package-lock.json ] && [ ! package-lock.json -nt node_modules/.package-lock.json ]; then
    return 0
  fi
  step "npm ci"
  npm ci --no-audit --no-fund --loglevel=error >/dev/null || fail "npm ci failed"
}

ensure_chromium
ensure_wasm_target
ensure_wasm_bindgen_cli
ensure_node_modules
