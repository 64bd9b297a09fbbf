#!/usr/bin/env bash
# The repository stands on its own: no tracked file points at the sibling folder the project's
# inputs were once delivered in. (The pattern is split so that this file does not match itself.)
set -euo pipefail
root="${1:?usage: check_standalone.sh REPO_ROOT}"
cd "$root"
pattern='\.\./shar''ed\b'
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  hits=$(git grep -n -I -E "$pattern" -- . || true)
else
  hits=$(grep -rn -I -E "$pattern" --exclude-dir=node_modules --exclude-dir='build*' --exclude-dir=.git . || true)
fi
if [ -n "$hits" ]; then
  echo "files outside the repository are referred to:"; echo "$hits"; exit 1
fi
echo "standalone: no tracked file refers to a folder beside the repository"
