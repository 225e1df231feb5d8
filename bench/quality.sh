#!/usr/bin/env bash
# Dance-quality benchmark: how close a model's dances come to its data, and how it behaves on
# real music (docs/quality.md).
#
#  1. Troupe-Synth songs that no training used (seeds from 9000 up; the bundled model's data is
#     seed 1), dancer counts 2..6 in turn, and a Troupe-Synth reference.
#  2. Every held-out song danced by the model with its ground truth's dancer count, three ways:
#     the DBN's paths as `generate` writes them by default (dbn), the same without foot locking
#     (dbn-raw: the model alone), and a formation plan's paths (plan).
#     A 100-song Troupe-Synth reference (20 per dancer count) scores each count against its own.
#  3. `troupe eval` of the ground truth and of each way against the reference, all dancer counts
#     and per count, and the generation wall time.
#  4. Real, full-length songs (Debian's wesnoth-1.16-music, installed when missing) danced by
#     REAL_DANCERS dancers on the DBN's paths, scored by the metrics that need no ground truth.
#
# Environment: MODEL (model directory; default the bundled one), SEED (9001), SONGS (15), REFERENCE_SONGS (100),
# SONG_SECONDS (24), REAL ("frantic traveling_minstrels battle"; empty skips), REAL_DANCERS (5),
# WAYS ("dbn dbn-raw plan": which ways to dance), THREADS (all cores), GENERATE_OPTIONS (extra `generate` options, e.g. "--steps 50"),
# WORK (/tmp/troupe-quality, removed first), BIN (build/troupe).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-build/troupe}
SEED=${SEED:-9001}
SONGS=${SONGS:-15}
REFERENCE_SONGS=${REFERENCE_SONGS:-100}
SONG_SECONDS=${SONG_SECONDS:-24}
REAL=${REAL-"frantic traveling_minstrels battle"}
REAL_DANCERS=${REAL_DANCERS:-5}
WAYS=${WAYS:-dbn dbn-raw plan}
THREADS=${THREADS:-$(nproc)}
WORK=${WORK:-/tmp/troupe-quality}
COUNTS=(2 3 4 5 6)
MUSIC_DIR=/usr/share/games/wesnoth/1.16/data/core/music
troupe() { "$BIN" --quiet --threads "$THREADS" "$@"; }
# --no-blend: the Blender exports are an export of the finished dance, not what is measured.
generate_options=(--no-blend ${MODEL:+--model "$MODEL"} ${GENERATE_OPTIONS:-})

# The `generate` options of a way (on one line; WORK holds no spaces), or an error.
way_options() {
  case $1 in
    dbn) ;;
    dbn-raw) echo --no-foot-lock ;;
    plan) echo --formation "$WORK/plan.json" ;;
    *) echo "WAYS: unknown way '$1' (dbn, dbn-raw, plan)" >&2 && return 2 ;;
  esac
}
for way in $WAYS; do way_options "$way" > /dev/null || exit 2; done

rm -rf "$WORK" && mkdir -p "$WORK"
troupe synth --out "$WORK/heldout" --sequences "$SONGS" --seconds "$SONG_SECONDS" --dancers 2,3,4,5,6 --seed "$SEED"
troupe synth --out "$WORK/reference" --sequences "$REFERENCE_SONGS" --seconds "$SONG_SECONDS" --dancers 2,3,4,5,6 --seed $((SEED + 1))

# A plan that any dancer count can follow: a line, a V, a circle, on the song's bars.
cat > "$WORK/plan.json" <<'EOF'
{ "spacing": 1.3,
  "keyframes": [ {"time": 0, "formation": "line"}, {"bar": 3, "formation": "v"}, {"bar": 7, "formation": "circle"} ] }
EOF

# Dances every held-out song into $WORK/<way>/<song>/ with `generate` options $2...
dance_heldout() {
  local way=$1
  shift
  local start
  start=$(date +%s.%N)
  for song in "$WORK"/heldout/musics/*.wav; do
    local name index
    name=$(basename "$song" .wav)
    index=$((10#$(echo "$name" | sed -E 's/^synth-s[0-9]+-([0-9]+)_.*/\1/')))
    troupe generate "$song" --dancers "${COUNTS[$((index % ${#COUNTS[@]}))]}" "${generate_options[@]}" "$@" \
      --out "$WORK/$way/$name" > /dev/null
  done
  echo "$way: $(awk "BEGIN {printf \"%.1f\", $(date +%s.%N) - $start}") s to dance $SONGS songs of $SONG_SECONDS s" \
    >> "$WORK/timings.txt"
}
for way in $WAYS; do
  # shellcheck disable=SC2046  # the options split into words on purpose
  dance_heldout "$way" $(way_options "$way")
done

without_constants() { sed '/^protocol constants:/,$d'; }  # `troupe eval --json` has them all
score() {
  echo
  echo "=== $1 ==="
  "$BIN" --quiet eval --generated "$2" --reference "$WORK/reference" --generated-split all --reference-split all |
    without_constants
}
score "ground truth (held-out Troupe-Synth, seed $SEED)" "$WORK/heldout"
for way in $WAYS; do score "model ${MODEL:-(bundled)}, $way" "$WORK/$way"; done
echo
cat "$WORK/timings.txt"

[ -n "$REAL" ] || exit 0
if [ ! -d "$MUSIC_DIR" ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends wesnoth-1.16-music
fi
start=$(date +%s.%N)
for track in $REAL; do
  troupe generate "$MUSIC_DIR/$track.ogg" --dancers "$REAL_DANCERS" "${generate_options[@]}" --out "$WORK/real/$track" \
    > /dev/null
done
echo
echo "=== real songs ($REAL), $REAL_DANCERS dancers, the DBN's paths, no ground truth ==="
echo "$(awk "BEGIN {printf \"%.1f\", $(date +%s.%N) - $start}") s to dance them"
"$BIN" --quiet eval --generated "$WORK/real" | without_constants
