#!/usr/bin/env bash
# Installs the Debian 12 packages Tentacle needs, only those that are missing (idempotent).
# docs/dependencies.md says what each one is for.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools libssl-dev
  libeigen3-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libprotobuf-dev protobuf-compiler
  libgtest-dev libgmock-dev libbenchmark-dev
  iproute2 procps
  clang-format git
  libzstd-dev zlib1g-dev
  nodejs npm
  python3-pandas python3-matplotlib python3-numpy
  libwebsocketpp-dev chromium
)

# Packages whose command may come from another package: NodeSource's nodejs ships npm itself and
# conflicts with Debian's npm package, so a working `npm` counts as npm installed.
declare -A command_of=([nodejs]=node [npm]=npm)

missing=()
for package in "${packages[@]}"; do
  if [ -n "${command_of[$package]:-}" ] && command -v "${command_of[$package]}" >/dev/null; then
    continue
  fi
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
