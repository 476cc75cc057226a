#!/usr/bin/env bash
# The SIMD flavour of the WASM codec for the bench: like wasm/build-wasm.sh but compiled with
# `-C target-feature=+simd128`, in its own target dir (changing RUSTFLAGS would otherwise
# rebuild everything in the shared one) and written to wasm/pkg/simd (ignored with wasm/pkg,
# and inside the folder the dev server may serve).
set -euo pipefail

wasm_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../wasm" && pwd)"
cd "$wasm_dir"

RUSTFLAGS="-C target-feature=+simd128" CARGO_TARGET_DIR=target/wasm-simd \
  cargo build --release --target wasm32-unknown-unknown --lib --quiet
wasm-bindgen --target web --out-dir pkg/simd \
  target/wasm-simd/wasm32-unknown-unknown/release/mocap_codec.wasm
