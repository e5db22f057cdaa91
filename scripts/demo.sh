#!/usr/bin/env bash
# The main job of `make demo`: track every shipped sample log and print its
# verdict.  The Makefile installs the package and runs this script with AMPT
# pointing at the venv's `ampt`.
set -euo pipefail
cd "$(dirname "$0")/.."
AMPT="${AMPT:-.venv/bin/ampt}"
OUT="${OUT:-out/demo}"

echo "\$ ampt --version"
"$AMPT" --version
echo
echo "\$ ampt config check configs/dextar.toml"
"$AMPT" config check configs/dextar.toml
echo

# the sample logs (see sample_logs/manifest.csv); the truth files beside them
# are never read by the tracker
status=0
for log in sample_logs/*.csv; do
  name="$(basename "$log" .csv)"
  [ "$name" = manifest ] && continue
  echo "\$ ampt track $log --out $OUT/$name --plot"
  set +e
  "$AMPT" track "$log" --config configs/dextar.toml --out "$OUT/$name" --plot
  rc=$?
  set -e
  # 0 success, 3 diverged, 4 empty are verdicts; anything else is a failure
  case $rc in 0|3|4) ;; *) status=$rc ;; esac
  echo
done
echo "figures and tables: $OUT/<name>/ (boxes.png, widths.png, efficiency.png, steps.parquet, summary.json)"
exit $status
