// Reads float arrays from a NumPy .npz in Node, from the zip and .npy specifications alone, so a
// test can compare what three.js makes of an export with the motion file it came from without
// going through Troupe's own reader (or needing NumPy).
import { readFileSync } from 'node:fs';

const END_OF_CENTRAL_DIRECTORY = 0x06054b50;
const CENTRAL_ENTRY = 0x02014b50;
const STORED = 0;  // np.savez and Troupe's writer store members uncompressed
const DTYPES = { '<f4': Float32Array, '<f8': Float64Array };

// Member name -> bytes, found through the central directory (local headers may omit the sizes).
function zipMembers(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let end = bytes.length - 22;
  while (end >= 0 && view.getUint32(end, true) !== END_OF_CENTRAL_DIRECTORY) --end;
  if (end < 0) throw new Error('not a zip file');
  const members = new Map();
  let at = view.getUint32(end + 16, true);
  for (let n = view.getUint16(end + 10, true); n > 0; --n) {
    if (view.getUint32(at, true) !== CENTRAL_ENTRY) throw new Error('bad zip central directory');
    const method = view.getUint16(at + 10, true);
    const size = view.getUint32(at + 20, true);
    const nameLength = view.getUint16(at + 28, true);
    const skip = nameLength + view.getUint16(at + 30, true) + view.getUint16(at + 32, true);
    const local = view.getUint32(at + 42, true);
    const name = bytes.subarray(at + 46, at + 46 + nameLength).toString('utf8');
    const start = local + 30 + view.getUint16(local + 26, true) + view.getUint16(local + 28, true);
    const data = bytes.subarray(start, start + size);
    if (method !== STORED) throw new Error(`${name}: compressed (zip method ${method}); only stored members are read`);
    members.set(name, data);
    at += 46 + skip;
  }
  return members;
}

// { shape, data } of a C-ordered little-endian float .npy.
function parseNpy(bytes, name) {
  if (bytes.subarray(0, 6).toString('latin1') !== '\x93NUMPY') throw new Error(`${name}: not a .npy`);
  const major = bytes[6];
  const headerLength = major === 1 ? bytes.readUInt16LE(8) : bytes.readUInt32LE(8);
  const headerStart = major === 1 ? 10 : 12;
  const header = bytes.subarray(headerStart, headerStart + headerLength).toString('latin1');
  const descr = /'descr':\s*'([^']+)'/.exec(header)?.[1];
  const Type = DTYPES[descr];
  if (!Type || !/'fortran_order':\s*False/.test(header)) throw new Error(`${name}: unsupported array (${header})`);
  const shape = /'shape':\s*\(([^)]*)\)/.exec(header)[1].split(',').filter((s) => s.trim()).map(Number);
  const body = bytes.subarray(headerStart + headerLength);
  const count = shape.reduce((a, b) => a * b, 1);
  // Copy, since the typed array must start at a multiple of its element size.
  const data = new Type(new Uint8Array(body.subarray(0, count * Type.BYTES_PER_ELEMENT)).buffer);
  return { shape, data };
}

// The named arrays of the .npz at `path`, as { name: { shape, data } }.
export function readNpz(path, names) {
  const members = zipMembers(readFileSync(path));
  const arrays = {};
  for (const name of names) {
    const member = members.get(`${name}.npy`);
    if (!member) throw new Error(`${path}: no '${name}'`);
    arrays[name] = parseNpy(member, `${path}: '${name}'`);
  }
  return arrays;
}
