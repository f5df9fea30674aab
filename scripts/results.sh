#!/usr/bin/env bash
# Reproduces docs/results.md: runs every experiment of [Diss] and gathers their Markdown reports, stamped
# with the commands, seed, date and commit that produced them.
#
#   bash scripts/results.sh [--full] [--seed N] [--out DIR] [--only NAME...] [--gather]
#
# --gather only rewrites docs/results.md from the reports already in DIR.
# --full runs [Diss]'s protocols (see each experiment's --help; all five with datasets from an empty DIR took
# 41.6 minutes on two cores at db4e8ba, see docs/results.md); without it the sizes are the reduced
# protocols below (a few minutes each). Figures stay in DIR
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
  [hanging]=""  # the full protocol: 600 views, ~2 min
  [lying]="--articles 70 --instances 2"
  [unfolding]="--starts 6"
  [pose]=""  # the full protocol: 12 articles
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
  start=$(date +%s)
  # shellcheck disable=SC2086
  "$tool" experiment "$name" --seed "$seed" --out "$out" $extra
  echo "clothsense experiment $name --seed $seed --out DIR $extra" > "$out/$name.command"
  echo $(( $(date +%s) - start )) > "$out/$name.seconds"  # wall time, data generation included
done

# Gather: the at-a-glance table (scripts/glance.py, from the reports' JSON), then every report, headings one level
# down, figure lines dropped (the images stay in $out). A hand-written summary between <!-- summary --> and
# <!-- /summary --> in the old docs/results.md is kept (below the table: prose only, the numbers are the table's).
doc=docs/results.md
tmp="$doc.tmp"
summary=""
[[ -f "$doc" ]] && summary="$(sed -n '/^<!-- summary -->$/,/^<!-- \/summary -->$/p' "$doc")"
{
  echo "# Results"
  echo
  echo "Every experiment of [Diss] on simulated data, as \`scripts/results.sh\` last produced it,"
  echo "gathered $(date -u +%Y-%m-%d) at commit $(git rev-parse --short HEAD), seed $seed, on $(nproc) CPU cores. Each section"
  echo "names the command that produced it; figures are written beside the reports in the run's output folder (not committed)."
  walls="" total=0
  for name in isolation hanging lying unfolding pose; do
    [[ -f "$out/$name.seconds" ]] || continue
    t=$(cat "$out/$name.seconds")
    total=$((total + t))
    walls+="${walls:+, }$name $t s"
  done
  [[ -n "$walls" ]] && echo "Wall time of the run (cached data reused where the output folder had it): $walls; total $(awk -v t="$total" 'BEGIN { printf "%.1f", t / 60 }') min."
  echo
  echo "## At a glance"
  echo
  echo "Generated from the run's reports by \`scripts/glance.py\`; 95 % intervals in brackets. [Diss]'s numbers are its own,"
  echo "on its robot and data; ours are on the simulated world, so they compare methods, not setups."
  echo
  python3 scripts/glance.py "$out"
  echo
  [[ -n "$summary" ]] && { echo "$summary"; echo; }
  for name in isolation hanging lying unfolding pose; do
    [[ -f "$out/$name.md" && -f "$out/$name.command" ]] || continue
    # The pose report's per-sequence table (~1300 rows at full size) stays in the run's pose.md.
    awk '/^## Every sequence/ { skip = 1; print "## Every sequence\n\nIn the run'"'"'s pose.md and pose.json (one row per sequence and run)."; next }
         skip && /^## / { skip = 0 } !skip' "$out/$name.md" |
    sed -e '/^!\[.*\](.*)$/d' -e '/^\*.*\*$/d' -e 's/^#/##/' | cat -s |
      awk -v cmd="$(cat "$out/$name.command")" 'NR == 1 { print; print ""; print "`" cmd "`"; next } { print }'
    echo
  done
} > "$tmp"
mv "$tmp" "$doc"
echo "wrote $doc" >&2
