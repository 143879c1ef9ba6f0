#!/usr/bin/env bash
# make_corpus.sh DEST: the seed corpora of the fuzz targets.
#   DEST/compile  every .csg of examples/ and tests/lang/, plus OpenSCAD's own
#                 examples exported to .csg when `openscad` is installed
#                 (redone only when missing)
#   DEST/query    query lines: valid rays, comments, garbage
# fuzz_interp shares DEST/compile.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
dest="${1:?usage: make_corpus.sh DEST}"
mkdir -p "$dest/compile" "$dest/query"

n=0
while IFS= read -r -d '' f; do
  rel="${f#"$root"/}"
  cp "$f" "$dest/compile/${rel//\//_}"
  n=$((n + 1))
done < <(find "$root/examples" "$root/tests/lang" "$root/tests/repl" -name '*.csg' -print0 2>/dev/null)

examples=/usr/share/openscad/examples
if command -v openscad >/dev/null && [ -d "$examples" ]; then
  for scad in "$examples"/*/*.scad; do
    out="$dest/compile/openscad_$(basename "$(dirname "$scad")")_$(basename "$scad" .scad).csg"
    [ -s "$out" ] || timeout 20 openscad -o "$out" "$scad" >/dev/null 2>&1 || rm -f "$out"
    n=$((n + 1))
  done
fi

# One ray per file, the way `csgc query` reads them.
i=0
while IFS= read -r line; do
  printf '%s\n' "$line" >"$dest/query/seed_$i"
  i=$((i + 1))
done <<'LINES'
0 0 5 0 0 -1
-10 0.25 0.5 1 0 0
  1.5e-3  -2.5E+4 .5 +1. 0 -1
# a comment
1 2 3 4 5
1 2 3 4 5 6 7
1e400 0 0 0 0 1
0 0 0 0 0 0
nan inf -inf 0 0 1
0x1p3 0 0 0 0 1
1e-400 0 0 0 0 1
LINES
echo "make_corpus: $n csg seeds, $i query seeds in $dest" >&2
