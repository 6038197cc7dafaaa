// Reads a LAS file with an independent implementation (@loaders.gl/las, the laz-rs based
// loader, which handles LAS 1.4) and prints what it found as one JSON object on stdout:
//   {"loader": ..., "version": "1.4", "point_format": 7, "count": N,
//    "first": [[x, y, z], ...], "min": [...], "max": [...], "has_color": true,
//    "first_colors": [[r, g, b], ...], "crs": {...}}
// Usage: node las_check.mjs FILE.las [FIRST_N]
// Exit status 2 with a message on stderr when the file cannot be read.
import {readFileSync} from 'node:fs';
import {createRequire} from 'node:module';
import {fileURLToPath, pathToFileURL} from 'node:url';

import {parse} from '@loaders.gl/core';
import {LAZRsLoader} from '@loaders.gl/las';

async function initLazRs() {
  // The loader fetch()es its WebAssembly next to its module, and Node's fetch cannot read
  // file: URLs, so hand the bytes to the same module instance the loader uses.
  // require.resolve works on Node 18 (Debian 12's nodejs) as well as 20.
  const index = pathToFileURL(createRequire(import.meta.url).resolve('@loaders.gl/las'));
  const glue = new URL('./libs/laz-rs-wasm/laz_rs_wasm.js', index);
  const wasm = new URL('./libs/laz-rs-wasm/laz_rs_wasm_bg.wasm', index);
  const mod = await import(glue.href);
  await mod.default({module_or_path: readFileSync(fileURLToPath(wasm))});
}

// loaders.gl does not expose the VLRs, so the CRS record is found here, straight from the
// R15 layout (header size at byte 94, VLR count at 100, 54-byte VLR headers).
function findCrs(bytes) {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const headerSize = dv.getUint16(94, true);
  const count = dv.getUint32(100, true);
  const text = (o, n) => {
    let s = '';
    for (let i = 0; i < n && bytes[o + i] !== 0; ++i) s += String.fromCharCode(bytes[o + i]);
    return s;
  };
  const out = {
    source: 'las_check.mjs VLR scan',
    global_encoding: dv.getUint16(6, true),
    wkt_records: 0,
    wkt: null,
  };
  let pos = headerSize;
  for (let i = 0; i < count; ++i) {
    const user = text(pos + 2, 16);
    const id = dv.getUint16(pos + 18, true);
    const len = dv.getUint16(pos + 20, true);
    if (user === 'LASF_Projection' && id === 2112) {
      out.wkt_records += 1;
      if (out.wkt === null) out.wkt = text(pos + 54, len);
    }
    pos += 54 + len;
  }
  return out;
}

async function main() {
  const [file, firstArg] = process.argv.slice(2);
  if (!file) {
    process.stderr.write('usage: node las_check.mjs FILE.las [FIRST_N]\n');
    process.exit(2);
  }
  const firstN = Number(firstArg ?? 10);
  const bytes = readFileSync(file);
  await initLazRs();
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const mesh = await parse(buffer, LAZRsLoader, {worker: false, las: {fp64: true, colorDepth: 'auto'}});
  const count = mesh.header.vertexCount;
  const pos = mesh.attributes.POSITION.value;
  const color = mesh.attributes.COLOR_0 ? mesh.attributes.COLOR_0.value : null;
  const first = [];
  const firstColors = [];
  for (let i = 0; i < Math.min(firstN, count); ++i) {
    first.push([pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]]);
    if (color) firstColors.push([color[4 * i], color[4 * i + 1], color[4 * i + 2]]);
  }
  const [min, max] = mesh.header.boundingBox;
  const result = {
    loader: 'LAZRsLoader (@loaders.gl/las)',
    version: mesh.loaderData.versionAsString,
    point_format: mesh.loaderData.pointsFormatId,
    count,
    first,
    min,
    max,
    has_color: color !== null,
    first_colors: firstColors,
    crs: findCrs(bytes),
  };
  process.stdout.write(JSON.stringify(result) + '\n');
}

main().catch((e) => {
  process.stderr.write(`las_check.mjs: ${e && e.stack ? e.stack : e}\n`);
  process.exit(2);
});
