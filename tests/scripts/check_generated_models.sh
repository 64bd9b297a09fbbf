#!/usr/bin/env bash
# The shipped models are exactly what their generators make from the data in the repository:
# scripts/build_whole_body_model.py from data/whole_body/ and scripts/build_benchmark_models.py
# from tests/data/boileau2015/, compared byte for byte with the committed files.
set -euo pipefail
root="${1:?usage: check_generated_models.sh REPO_ROOT}"
py=/usr/bin/python3; [ -x "$py" ] || py=python3
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$py" "$root/scripts/build_whole_body_model.py" --out "$tmp/whole_body.json" >/dev/null
"$py" "$root/scripts/build_benchmark_models.py" --out "$tmp/benchmarks" >/dev/null
status=0
cmp "$tmp/whole_body.json" "$root/models/whole_body.json" || { echo "models/whole_body.json differs from its generator's output"; status=1; }
for f in cca.json aortic_bifurcation.json; do
  cmp "$tmp/benchmarks/$f" "$root/models/benchmarks/$f" || { echo "models/benchmarks/$f differs from its generator's output"; status=1; }
done
[ $status -eq 0 ] && echo "generated models: whole_body.json, cca.json, aortic_bifurcation.json reproduced byte for byte"
exit $status
