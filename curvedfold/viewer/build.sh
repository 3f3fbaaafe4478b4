#!/bin/sh
# How curvedfold/viewer/three.min.js was made (run it to update three.js; needs node and npm).
# three 0.187.0 (MIT, LICENSE.three) from npm, the parts entry.js names, bundled with
# esbuild 0.28.2 into one script that defines the global THREE (no modules, so the viewer's
# HTML file can inline it and needs nothing from the network when it is opened).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
npm install --no-audit --no-fund three@0.187.0 esbuild@0.28.2 >/dev/null
cp "$here/entry.js" .
./node_modules/.bin/esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
  --legal-comments=eof --target=es2020 --outfile="$here/three.min.js"
cp node_modules/three/LICENSE "$here/LICENSE.three"
