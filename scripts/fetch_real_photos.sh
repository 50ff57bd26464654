#!/usr/bin/env bash
# Re-make tests/data/real_photos from its source: real photographs (hands making "paper", and
# people without a hand in view) that OpenCV's documentation ships, taken from Debian's
# opencv-doc package (Apache-2.0 AND BSD-3-Clause, see tests/data/real_photos/SOURCES.md).
# The files are copied byte for byte and checked against the sums in SOURCES.md.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="${1:-$root/tests/data/real_photos}"
version="4.6.0+dfsg-12"  # the Debian 12 package the sums were taken from
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
(cd "$work" && apt-get download "opencv-doc=$version" >/dev/null 2>&1) \
    || { echo "apt-get download opencv-doc=$version failed: is the Debian mirror reachable, and are the" \
              "package lists there (apt-get update)?" >&2; exit 1; }
dpkg-deb -x "$work"/opencv-doc_*.deb "$work/x"
doc="$work/x/usr/share/doc/opencv-doc"
# class  file-in-the-package
while read -r cls path; do
    mkdir -p "$dest/$cls"
    cp "$doc/$path" "$dest/$cls/$(basename "$path")"
done <<'LIST'
paper opencv4/html/handSrc.jpg
paper opencv4/html/handDst.jpg
paper opencv4/html/Back_Projection_Theory0.jpg
paper opencv4/html/Back_Projection_Theory2.jpg
paper opencv4/html/Back_Projection1_Source_Image.jpg
paper opencv4/html/Histogram_Comparison_Source_1.jpg
paper opencv4/html/Histogram_Comparison_Source_2.jpg
paper opencv4/html/Hull_Original_Image.jpg
none opencv4/html/227943776_1.jpg
none opencv4/html/230501201_1.jpg
none examples/data/messi5.jpg
LIST
sums="$root/tests/data/real_photos/SOURCES.md"
(cd "$dest" && grep -E '^[0-9a-f]{64}  ' "$sums" | sha256sum --check --quiet) \
    || { echo "the photos in $dest differ from the sums in $sums" >&2; exit 1; }
echo "wrote $(find "$dest" -name '*.jpg' | wc -l) photos to $dest"
