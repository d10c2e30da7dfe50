#!/usr/bin/env bash
# Checks that the C++ sources of the repository follow its .clang-format: lists every file
# clang-format would change and exits with 1 if there is one. Run from anywhere; the CTest test
# clang_format runs it. Fix the files with: clang-format -i FILE...
# The tree is formatted with Debian 12's clang-format (14); another version may format some
# lines differently.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

if command -v clang-format-14 >/dev/null 2>&1; then
  clang_format=clang-format-14
elif command -v clang-format >/dev/null 2>&1; then
  clang_format=clang-format
else
  echo "check_format: error: clang-format is not installed (bash scripts/install_dependencies.sh)" >&2
  exit 1
fi

# The C++ files: those git tracks, or, outside a git checkout (a source archive), all under the
# project's folders.
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -- '*.h' '*.cpp')
else
  mapfile -t files < <(find bench experiments fuzz python render rl sim tests \
                         \( -name '*.h' -o -name '*.cpp' \) -type f | sort)
fi
if [[ ${#files[@]} -eq 0 ]]; then
  echo "check_format: error: no C++ files found in $(pwd)" >&2
  exit 1
fi

# One clang-format over all files; each change it would make is a warning "FILE:LINE:COL: ...".
unformatted=()
mapfile -t unformatted < <("${clang_format}" --dry-run "${files[@]}" 2>&1 |
                           sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: .*$/\1/p' | sort -u)
if [[ ${#unformatted[@]} -gt 0 ]]; then
  echo "check_format: ${#unformatted[@]} of ${#files[@]} files do not follow .clang-format" \
       "(${clang_format} -i FILE... fixes them):" >&2
  printf '  %s\n' "${unformatted[@]}" >&2
  exit 1
fi
echo "check_format: all ${#files[@]} C++ files follow .clang-format (${clang_format})"
