#!/usr/bin/env bash
# Build the codec for the browser: cargo (wasm32, release) → wasm-bindgen --target web → wasm/pkg.
# wasm-opt is skipped on purpose: Debian's binaryen 108 emits broken modules (see TOOLCHAIN.md).
set -euo pipefail

crate_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$crate_dir"

cargo build --release --target wasm32-unknown-unknown --lib --quiet
wasm-bindgen --target web --out-dir pkg \
  target/wasm32-unknown-unknown/release/mocap_codec.wasm
