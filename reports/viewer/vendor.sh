#!/bin/sh
# Regenerates reports/viewer/vendor/ from the pinned npm packages of package.json (three,
# draco3d, esbuild): three.js's parts the viewer uses as one minified classic script, and
# Draco's decoder (JavaScript glue and WebAssembly) copied as published. The build embeds
# vendor/ into the binary (cmake/EmbedViewer.cmake), so building needs no npm; the test
# ViewerVendor.MatchesPinnedNpmPackages checks that vendor/ is what this script makes.
#   sh reports/viewer/vendor.sh [out dir]      (after `npm ci` in reports/viewer)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$here/vendor}
mkdir -p "$out"
cd "$here"
node_modules/.bin/esbuild three_entry.js --bundle --minify --format=iife \
  --global-name=HMThree --target=es2020 --legal-comments=eof --log-level=warning \
  --outfile="$out/three.bundle.min.js"
cp node_modules/draco3d/draco_decoder_nodejs.js "$out/draco_decoder.js"
cp node_modules/draco3d/draco_decoder.wasm "$out/draco_decoder.wasm"
cp node_modules/three/LICENSE "$out/LICENSE.three"
