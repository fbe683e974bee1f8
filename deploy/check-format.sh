#!/usr/bin/env bash
# Checks that every tracked C and C++ file is formatted by .clang-format (docs/style.md); names the
# ones that are not. --fix formats them instead. Exit 0: all formatted (or fixed), 1: some are
# not, 2: clang-format is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
fix=0
[[ "${1:-}" == "--fix" ]] && fix=1
if ! command -v clang-format >/dev/null 2>&1; then
  echo "check-format: clang-format is not installed (bash deploy/install-deps.sh)" >&2
  exit 2
fi
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -- '*.h' '*.cc' '*.c')
else
  mapfile -t files < <(find idl libs services tests firmware -name '*.h' -o -name '*.cc' -o -name '*.c' | sort)
fi
if ((fix)); then
  clang-format -i "${files[@]}"
  echo "check-format: formatted ${#files[@]} files"
  exit 0
fi
# One clang-format run for all files; it names each file that differs in its warnings.
mapfile -t bad < <(clang-format --dry-run --Werror "${files[@]}" 2>&1 |
  sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' | sort -u)
if ((${#bad[@]})); then
  echo "check-format: ${#bad[@]} of ${#files[@]} files are not formatted (fix: bash deploy/check-format.sh --fix):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "check-format: all ${#files[@]} files formatted"
