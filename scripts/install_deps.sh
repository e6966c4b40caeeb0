#!/usr/bin/env bash
# Installs everything ralc needs to build, test and run on Debian 12 (bookworm), toolchain included.
# Idempotent: when every package is already installed it does nothing (no network access at all).
# Run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  # Toolchain.
  build-essential cmake ninja-build pkg-config ca-certificates
  # Middleware: Fast DDS 2.9, Fast CDR, the IDL generator (brings a headless JRE) and the CLI tools.
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools libtinyxml2-dev
  # Algorithms.
  libeigen3-dev libceres-dev libsuitesparse-dev liboctomap-dev libprotobuf-dev protobuf-compiler zlib1g-dev libbox2d-dev
  # Utilities used instead of hand-written code.
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libpng-dev
  # MCAP recordings with zstd chunks (ralc record --compression zstd).
  libzstd-dev
  # ralc view: the HTTP server (cpp-httplib); its test takes a screenshot with headless Chromium.
  libcpp-httplib-dev chromium
  # Tests and the tools multi-process tests use (ip, ps, pkill).
  libgtest-dev libgmock-dev iproute2 procps
  # Fuzzing (scripts/fuzz, the fuzz_*_30s tests): clang 14 with libFuzzer and the sanitizer runtimes;
  # llvm-14 for llvm-symbolizer (readable sanitizer stacks).
  clang-14 libclang-rt-14-dev llvm-14
  # DDS Security credentials (ralc security init signs with the openssl command).
  openssl
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install_deps: must run as root (missing: ${missing[*]})" >&2; exit 2; fi
fi

echo "install_deps: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${PACKAGES[@]}"
echo "install_deps: done"
