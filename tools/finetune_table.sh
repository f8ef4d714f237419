#!/usr/bin/env bash
# Accuracy against images per gesture: the shipped model fine-tuned
# (afeis train --init models/gestures.afm) against a model trained from
# scratch, on a data set that is NOT the shipped model's synthetic diver: the
# synthetic diver rendered with another glove colour, larger hands and a
# wider lens, segmented with a calibration that `afeis calibrate` makes from
# one of its frames. Prints a Markdown table (docs/recognition.md,
# "Fine-tuning"); everything else goes to WORK/log.txt.
#
#   tools/finetune_table.sh [--quick] [--afeis BIN] [--work DIR] [--threads T]
#
# --quick: 5, 10, 20 images per gesture and 10 test frames per gesture
# (about 10 min on a quiet 2-core machine); full (about 50 min): 5, 10, 20, 50, 100 and 20
# test frames per gesture. Everything is seeded: the same command gives the
# same table (the thread count changes no number).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
afeis="$here/build/app/afeis"
work=""
threads=1
quick=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1 ;;
    --afeis) afeis="$2"; shift ;;
    --work) work="$2"; shift ;;
    --threads) threads="$2"; shift ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "finetune_table.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
[[ -x "$afeis" ]] || { echo "finetune_table.sh: no afeis binary at $afeis (build it, or --afeis BIN)" >&2; exit 2; }
model="$here/models/gestures.afm"
if [[ $quick == 1 ]]; then sizes=(5 10 20); test_per=10; else sizes=(5 10 20 50 100); test_per=20; fi
max=${sizes[-1]}
[[ -n "$work" ]] || work="$(mktemp -d /tmp/finetune_table.XXXXXX)"
mkdir -p "$work"
log="$work/log.txt"
: >"$log"
run() { echo "+ $*" >>"$log"; "$@" >>"$log" 2>&1; }

# The other team's diver: a magenta glove (hue 330 deg; the shipped diver's is
# orange, 24 deg) that is thick like a 5 mm neoprene mitten (widths x 1.6,
# fingers x 0.7), hands 15 % larger, a 75 deg lens instead of ~60 deg.
scene=(--glove-hue 330 --hand-scale 1.15 --finger-scale 0.7 --girth-scale 1.6 --camera-fov 75
  --format jpg --threads "$threads")
run "$afeis" synth dataset --out "$work/pool" --per-class "$max" --seed 7101 "${scene[@]}"
run "$afeis" synth dataset --out "$work/test" --per-class "$test_per" --seed 7202 "${scene[@]}"

# The calibration: afeis calibrate on the glove's box (from labels.csv: a
# helper would draw it around the glove) in the first frame of every tenth
# gesture, 5 views under different light and water; the glove's range is the
# union of their ranges (a range that wraps through hue 0 is left out), the
# rest of the configuration the first one's.
views=()
while IFS=, read -r file x y w h _; do
  [[ "$w" != 0 ]] || continue
  out="$work/glove_${#views[@]}.yaml"
  run "$afeis" calibrate --image "$work/pool/$file" --roi "$x,$y,$w,$h" --out "$out" && views+=("$out")
done < <(awk -F, -v per="$max" 'NR > 1 && ($6 % (10 * per)) == 0' "$work/pool/labels.csv")
[[ ${#views[@]} -gt 0 ]] || { echo "finetune_table.sh: no calibration could be made (see $log)" >&2; exit 1; }
awk '
  FNR == 1 { file++ }
  { if (match($0, /^  (h_low|h_high|s_low|s_high|v_low|v_high): *[0-9]+/)) {
      split(substr($0, 3), kv, ":"); key = kv[1]; val = kv[2] + 0; v[file, key] = val } }
  file == 1 { line[FNR] = $0; lines = FNR }
  END {
    for (f = 1; f <= file; f++) {
      if (v[f, "h_low"] > v[f, "h_high"]) continue
      if (!(("h_low") in lo) || v[f, "h_low"] < lo["h_low"]) lo["h_low"] = v[f, "h_low"]
      if (!(("s_low") in lo) || v[f, "s_low"] < lo["s_low"]) lo["s_low"] = v[f, "s_low"]
      if (!(("v_low") in lo) || v[f, "v_low"] < lo["v_low"]) lo["v_low"] = v[f, "v_low"]
      if (!(("h_high") in lo) || v[f, "h_high"] > lo["h_high"]) lo["h_high"] = v[f, "h_high"]
      if (!(("s_high") in lo) || v[f, "s_high"] > lo["s_high"]) lo["s_high"] = v[f, "s_high"]
      if (!(("v_high") in lo) || v[f, "v_high"] > lo["v_high"]) lo["v_high"] = v[f, "v_high"]
    }
    for (i = 1; i <= lines; i++) {
      l = line[i]
      if (match(l, /^  (h_low|h_high|s_low|s_high|v_low|v_high):/)) {
        split(substr(l, 3), kv, ":"); l = "  " kv[1] ": " lo[kv[1]]
      }
      print l
    }
  }' "${views[@]}" >"$work/glove.yaml"
echo "calibration (union of ${#views[@]} views):" >>"$log"
cat "$work/glove.yaml" >>"$log"

# accuracy MODEL EVAL-FLAGS...: eval's accuracy (the last line's JSON).
accuracy() {
  local out
  out="$("$afeis" eval --model "$1" --threads "$threads" "${@:2}" 2>>"$log" | tail -n 1)"
  echo "eval $*: $out" >>"$log"
  sed -E 's/.*"accuracy":([0-9.]+).*/\1/' <<<"$out"
}
pct() { awk -v a="$1" 'BEGIN { printf "%.1f %%", 100 * a }'; }

seg=(--segmentation "$work/glove.yaml")
# The shipped diver, to see what fine-tuning forgets: 10 fresh frames a gesture.
shipped_check=(--data synthetic --per-class 10 --seed 7303)
test=(--data "$work/test" "${seg[@]}")
base="$(accuracy "$model" "${test[@]}")"
base_shipped="$(accuracy "$model" "${shipped_check[@]}")"

echo "| images per gesture | fine-tuned (--init) | --init --freeze conv | from scratch | --init --synthetic-mix 0.5 | shipped diver: --init / + mix 0.5 |"
echo "| ---: | ---: | ---: | ---: | ---: | ---: |"
echo "| 0 (the shipped model) | $(pct "$base") | - | - | - | $(pct "$base_shipped") |"
for n in "${sizes[@]}"; do
  # The first n frames of each gesture of the pool.
  dir="$work/train_$n"
  rm -rf "$dir"
  for g in "$work"/pool/*/; do
    g="$(basename "$g")"
    mkdir -p "$dir/$g"
    for ((k = 0; k < n; ++k)); do ln -s "$work/pool/$g/$(printf '%06d' "$k").jpg" "$dir/$g/"; done
  done
  run "$afeis" train --init "$model" --data "$dir" "${seg[@]}" --threads "$threads" --out "$work/ft_$n.afm"
  run "$afeis" train --init "$model" --freeze conv --data "$dir" "${seg[@]}" --threads "$threads" \
    --out "$work/frozen_$n.afm"
  run "$afeis" train --init "$model" --synthetic-mix 0.5 --data "$dir" "${seg[@]}" --threads "$threads" \
    --out "$work/mix_$n.afm"
  run "$afeis" train --data "$dir" "${seg[@]}" --threads "$threads" --out "$work/scratch_$n.afm"
  ft="$(accuracy "$work/ft_$n.afm" "${test[@]}")"
  fr="$(accuracy "$work/frozen_$n.afm" "${test[@]}")"
  mx="$(accuracy "$work/mix_$n.afm" "${test[@]}")"
  sc="$(accuracy "$work/scratch_$n.afm" "${test[@]}")"
  ft_shipped="$(accuracy "$work/ft_$n.afm" "${shipped_check[@]}")"
  mx_shipped="$(accuracy "$work/mix_$n.afm" "${shipped_check[@]}")"
  echo "| $n | $(pct "$ft") | $(pct "$fr") | $(pct "$sc") | $(pct "$mx") | $(pct "$ft_shipped") / $(pct "$mx_shipped") |"
done
echo
echo "test: $test_per frames per gesture of the changed diver (seed 7202, $((test_per * 50)) frames);" \
  "shipped diver: 10 per gesture (seed 7303); work files and log in $work"
