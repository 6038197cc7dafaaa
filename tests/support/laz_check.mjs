// Decodes a LAZ file with laz-perf (the reference LASzip decoder compiled to WebAssembly) and
// prints one JSON object on stdout. With a reference LAS file, every decoded point record is
// compared field by field with the LAS file's record of the same index.
//   node laz_check.mjs FILE.laz [REFERENCE.las] [--dump N] [--csv OUT.csv]
// Output: {"decoder": "laz-perf", "count": N, "point_format": 7, "point_length": 36,
//          "compared": N, "identical": true, "first_mismatch": null, "points": [...]}
// --dump N adds the first N decoded points with every field; --csv writes all of them.
// Exit status: 0 when decoded (and identical, if a reference was given), 1 on a mismatch,
// 2 with a message on stderr when a file cannot be read or decoded.
import {readFileSync, writeFileSync} from 'node:fs';
import {createRequire} from 'node:module';

const require = createRequire(import.meta.url);
const {createLazPerf} = require('laz-perf');

// LAS 1.4 R15 point data record formats 6-8: offset, size, reader of each field.
const FIELDS = [
  ['x', 0, (d, o) => d.getInt32(o, true)],
  ['y', 4, (d, o) => d.getInt32(o, true)],
  ['z', 8, (d, o) => d.getInt32(o, true)],
  ['intensity', 12, (d, o) => d.getUint16(o, true)],
  ['return_number', 14, (d, o) => d.getUint8(o) & 15],
  ['number_of_returns', 14, (d, o) => d.getUint8(o) >> 4],
  ['classification_flags', 15, (d, o) => d.getUint8(o) & 15],
  ['scanner_channel', 15, (d, o) => (d.getUint8(o) >> 4) & 3],
  ['scan_direction', 15, (d, o) => (d.getUint8(o) >> 6) & 1],
  ['edge_of_flight_line', 15, (d, o) => d.getUint8(o) >> 7],
  ['classification', 16, (d, o) => d.getUint8(o)],
  ['user_data', 17, (d, o) => d.getUint8(o)],
  ['scan_angle', 18, (d, o) => d.getInt16(o, true)],
  ['point_source_id', 20, (d, o) => d.getUint16(o, true)],
  // The bit pattern, so that -0.0 and NaN payloads are compared exactly too.
  ['gps_time_bits', 22, (d, o) => d.getBigUint64(o, true).toString(16)],
  ['red', 30, (d, o) => d.getUint16(o, true)],
  ['green', 32, (d, o) => d.getUint16(o, true)],
  ['blue', 34, (d, o) => d.getUint16(o, true)],
  ['nir', 36, (d, o) => d.getUint16(o, true)],
];

function fieldsOf(format, length) {
  const end = format === 6 ? 30 : format === 7 ? 36 : 38;
  return FIELDS.filter(([, off]) => off < Math.min(end, length));
}

function decodeRecord(bytes, fields) {
  const d = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const out = {};
  for (const [name, off, get] of fields) out[name] = get(d, off);
  return out;
}

function lasPoints(path) {
  const b = readFileSync(path);
  const d = new DataView(b.buffer, b.byteOffset, b.byteLength);
  if (b.toString('latin1', 0, 4) !== 'LASF') throw new Error(`${path}: not a LAS file`);
  if ((d.getUint8(104) & 0xc0) !== 0) throw new Error(`${path}: compressed, expected LAS`);
  const offset = d.getUint32(96, true);
  const length = d.getUint16(105, true);
  const count = Number(d.getBigUint64(247, true));
  return {bytes: b, offset, length, count, format: d.getUint8(104) & 0x3f};
}

async function main() {
  const args = process.argv.slice(2);
  let dump = 0, csv = null;
  const files = [];
  for (let i = 0; i < args.length; ++i) {
    if (args[i] === '--dump') dump = Number(args[++i]);
    else if (args[i] === '--csv') csv = args[++i];
    else files.push(args[i]);
  }
  if (files.length < 1) {
    process.stderr.write('usage: node laz_check.mjs FILE.laz [REFERENCE.las] [--dump N]\n');
    process.exit(2);
  }
  const [lazPath, lasPath] = files;
  const ref = lasPath ? lasPoints(lasPath) : null;
  const data = readFileSync(lazPath);
  const lp = await createLazPerf();
  const file = new lp.LASZip();
  const src = lp._malloc(data.length);
  lp.HEAPU8.set(data, src);
  let dst = 0;
  try {
    file.open(src, data.length);
  } catch (e) {
    throw new Error(`${lazPath}: laz-perf cannot open it: ${lp.getExceptionMessage?.(e) ?? e}`);
  }
  const count = file.getCount();
  const format = file.getPointFormat();
  const length = file.getPointLength();
  const fields = fieldsOf(format, length);
  dst = lp._malloc(length);
  const result = {decoder: 'laz-perf', count, point_format: format, point_length: length,
                  compared: 0, identical: null, first_mismatch: null, points: []};
  if (ref && (ref.count !== count || ref.length !== length || ref.format !== format)) {
    result.identical = false;
    result.first_mismatch = {what: 'header', laz: {count, format, length},
                             las: {count: ref.count, format: ref.format, length: ref.length}};
  }
  const rows = csv ? [fields.map(f => f[0]).join(',')] : null;
  for (let i = 0; i < count && result.first_mismatch === null; ++i) {
    file.getPoint(dst);
    const rec = lp.HEAPU8.subarray(dst, dst + length);
    if (i < dump || rows) {
      const p = decodeRecord(rec, fields);
      if (i < dump) result.points.push(p);
      if (rows) rows.push(Object.values(p).join(','));
    }
    if (ref) {
      const o = ref.offset + i * length;
      const want = ref.bytes.subarray(o, o + length);
      if (Buffer.compare(Buffer.from(rec), want) !== 0) {
        const a = decodeRecord(rec, fields), b = decodeRecord(want, fields);
        const diff = fields.map(f => f[0]).filter(n => a[n] !== b[n]);
        result.first_mismatch = {point: i, fields: diff, laz: a, las: b};
      }
      result.compared = i + 1;
    }
  }
  if (ref) result.identical = result.first_mismatch === null && result.compared === count;
  if (rows) writeFileSync(csv, rows.join('\n') + '\n');
  lp._free(dst);
  lp._free(src);
  file.delete();
  process.stdout.write(JSON.stringify(result) + '\n');
  process.exit(result.identical === false ? 1 : 0);
}

main().catch((e) => {
  process.stderr.write(`laz_check: ${e.message ?? e}\n`);
  process.exit(2);
});
