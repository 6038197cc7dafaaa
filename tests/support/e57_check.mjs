// Reads an E57 file with an independent implementation (npm web-e57: the Rust `e57` crate
// compiled to WebAssembly; every scan, its pose applied) and prints one JSON object on stdout:
//   {"reader": "web-e57", "count": N, "min": [x, y, z], "max": [...],
//    "columns": C, "first": [[x, y, z(, r, g, b)], ...]}
// Usage: node e57_check.mjs FILE.e57 [FIRST_N]
// Exit status 2 with a message on stderr when the file cannot be read.
import {readFileSync} from 'node:fs';
import {createRequire} from 'node:module';

async function loadReader() {
  // The package's entry imports its .wasm as an ES module, which Node does not do without a
  // flag: instantiate the module by hand against the package's own glue.
  const require = createRequire(import.meta.url);
  const entry = require.resolve('web-e57');
  const glueUrl = new URL('./e57_bg.js', 'file://' + entry);
  const glue = await import(glueUrl.href);
  const wasm = readFileSync(new URL('./e57_bg.wasm', 'file://' + entry));
  const {instance} = await WebAssembly.instantiate(wasm, {'./e57_bg.js': glue});
  glue.__wbg_set_wasm(instance.exports);
  return glue;
}

const [file, firstText] = process.argv.slice(2);
if (!file) {
  console.error('usage: node e57_check.mjs FILE.e57 [FIRST_N]');
  process.exit(2);
}
const first = Number(firstText ?? 10);
let text;
try {
  const reader = await loadReader();
  text = reader.convertE57(new Uint8Array(readFileSync(file)), 'XYZ');
} catch (e) {
  console.error(`${file}: web-e57 cannot read it: ${e}`);
  process.exit(2);
}
const min = [Infinity, Infinity, Infinity];
const max = [-Infinity, -Infinity, -Infinity];
const out = {reader: 'web-e57', count: 0, min, max, columns: 0, first: []};
for (const line of text.split('\n')) {
  if (!line.trim()) continue;
  const v = line.trim().split(/\s+/).map(Number);
  out.columns = v.length;
  for (let k = 0; k < 3; ++k) {
    min[k] = Math.min(min[k], v[k]);
    max[k] = Math.max(max[k], v[k]);
  }
  if (out.count < first) out.first.push(v);
  out.count += 1;
}
console.log(JSON.stringify(out));
