#!/usr/bin/env bash
# Reproduces docs/results.md: runs every experiment of [Diss] and gathers their Markdown reports, stamped
# with the commands, seed, date and commit that produced them.
#
#   bash scripts/results.sh [--full] [--seed N] [--out DIR] [--only NAME...] [--gather]
#
# --gather only rewrites docs/results.md from the reports already in DIR.
# Without --full the sizes are the reduced protocols below (a few hours of CPU on two cores for all of
# them); --full runs [Diss]'s protocols (much longer: see each experiment's --help). Figures stay in DIR
# (docs/results.md links none: generated images are not committed). Experiments already run into DIR
# reuse their cached data (DIR/data).
set -euo pipefail
cd "$(dirname "$0")/.."

full=0
gather=0
seed=1
out=results
only=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --full) full=1 ;;
    --gather) gather=1 ;;
    --seed) seed="$2"; shift ;;
    --out) out="$2"; shift ;;
    --only) shift; while [[ $# -gt 0 && "$1" != --* ]]; do only+=("$1"); shift; done; continue ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "results.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

declare -A flags=(
  [isolation]="--piles 4"
  [hanging]="--items 5 --grasps 4"
  [lying]="--articles 70 --instances 2"
  [unfolding]="--starts 2"
  [pose]=""
)
names=(isolation hanging lying unfolding pose)
[[ ${#only[@]} -gt 0 ]] && names=("${only[@]}")

bash scripts/build.sh >/dev/null
tool=./build/apps/clothsense/clothsense
mkdir -p "$out"
[[ $gather -eq 1 ]] && names=()
for name in "${names[@]}"; do
  [[ -v "flags[$name]" ]] || { echo "results.sh: no experiment '$name'" >&2; exit 2; }
  extra=""
  [[ $full -eq 0 ]] && extra="${flags[$name]}"
  echo "== experiment $name $extra" >&2
  # shellcheck disable=SC2086
  "$tool" experiment "$name" --seed "$seed" --out "$out" $extra
  echo "clothsense experiment $name --seed $seed --out DIR $extra" > "$out/$name.command"
done

# Gather: every report, headings one level down, figure lines dropped (the images stay in $out).
doc=docs/results.md
tmp="$doc.tmp"
{
  echo "# Results"
  echo
  echo "Every experiment of [Diss] on simulated data, as \`scripts/results.sh\` last produced it."
  echo "Commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src include apps || echo ' (with uncommitted changes)'),"
  echo "$(date -u +%Y-%m-%d), seed $seed, on $(nproc) CPU cores. Each section names the command that produced it; figures are"
  echo "written beside the reports in the run's output folder (not committed)."
  echo
  for name in isolation hanging lying unfolding pose; do
    [[ -f "$out/$name.md" && -f "$out/$name.command" ]] || continue
    echo "## $name"
    echo
    echo "\`$(cat "$out/$name.command")\`"
    echo
    sed -e '/^!\[.*\](.*)$/d' -e '/^\*.*\*$/d' -e 's/^#/##/' "$out/$name.md" | cat -s
    echo
  done
} > "$tmp"
mv "$tmp" "$doc"
echo "wrote $doc" >&2
