// A UV sphere of the unit radius as a binary glTF, for timing frames against model size
// (README, "Scaling"): SEGMENTS around, RINGS from pole to pole, so 2 × SEGMENTS ×
// (RINGS − 1) triangles (32 16: 960; 100 50: 9 800; 316 158: 99 224; 1000 500: 998 000).
// Positions, normals and 32-bit indices, no material (glTF's default).
//
// Run: node scripts/uv-sphere-glb.mjs SEGMENTS RINGS OUT.glb

import fs from "node:fs";

const [segments, rings] = process.argv.slice(2, 4).map(Number);
const out = process.argv[4];
if (!(segments >= 3 && rings >= 2 && out)) {
  console.error("usage: node scripts/uv-sphere-glb.mjs SEGMENTS RINGS OUT.glb (SEGMENTS >= 3, RINGS >= 2)");
  process.exit(2);
}

// Vertices on rings + 1 latitudes (the poles included) by segments + 1 longitudes (the
// seam twice, as a textured sphere would have it).
const columns = segments + 1;
const vertexCount = (rings + 1) * columns;
const positions = new Float32Array(vertexCount * 3);
for (let j = 0; j <= rings; j++) {
  const theta = (Math.PI * j) / rings;
  for (let i = 0; i <= segments; i++) {
    const phi = (2 * Math.PI * i) / segments;
    const k = (j * columns + i) * 3;
    positions[k] = Math.sin(theta) * Math.sin(phi);
    positions[k + 1] = Math.cos(theta);
    positions[k + 2] = Math.sin(theta) * Math.cos(phi);
  }
}
// On the unit sphere the normal is the position.
const normals = positions.slice();

// Counter-clockwise seen from outside; the rings next to the poles are fans (their
// triangles at the pole itself would have no area).
const triangles = [];
for (let j = 0; j < rings; j++) {
  for (let i = 0; i < segments; i++) {
    const a = j * columns + i, b = a + columns, c = b + 1, d = a + 1;
    if (j !== 0) triangles.push(a, b, d);
    if (j !== rings - 1) triangles.push(d, b, c);
  }
}
const indices = Uint32Array.from(triangles);

const pad4 = (n) => (n + 3) & ~3;
const views = [positions, normals, indices];
const offsets = [];
let length = 0;
for (const v of views) {
  offsets.push(length);
  length = pad4(length + v.byteLength);
}
const bin = Buffer.alloc(length);
views.forEach((v, i) => Buffer.from(v.buffer, v.byteOffset, v.byteLength).copy(bin, offsets[i]));

const gltf = {
  asset: { version: "2.0", generator: "envmap scripts/uv-sphere-glb.mjs" },
  scene: 0,
  scenes: [{ nodes: [0] }],
  nodes: [{ mesh: 0, name: `uv-sphere-${segments}x${rings}` }],
  meshes: [{ primitives: [{ attributes: { POSITION: 0, NORMAL: 1 }, indices: 2 }] }],
  buffers: [{ byteLength: length }],
  bufferViews: views.map((v, i) => ({
    buffer: 0,
    byteOffset: offsets[i],
    byteLength: v.byteLength,
    target: i < 2 ? 34962 : 34963,
  })),
  accessors: [
    { bufferView: 0, componentType: 5126, count: vertexCount, type: "VEC3", min: [-1, -1, -1], max: [1, 1, 1] },
    { bufferView: 1, componentType: 5126, count: vertexCount, type: "VEC3" },
    { bufferView: 2, componentType: 5125, count: indices.length, type: "SCALAR" },
  ],
};

// GLB: the header, then the JSON chunk (padded with spaces) and the binary chunk.
const json = Buffer.from(JSON.stringify(gltf));
const jsonChunk = Buffer.alloc(pad4(json.length), 0x20);
json.copy(jsonChunk);
const chunk = (type, data) => {
  const head = Buffer.alloc(8);
  head.writeUInt32LE(data.length, 0);
  head.writeUInt32LE(type, 4);
  return Buffer.concat([head, data]);
};
const body = Buffer.concat([chunk(0x4e4f534a, jsonChunk), chunk(0x004e4942, bin)]);
const header = Buffer.alloc(12);
header.writeUInt32LE(0x46546c67, 0);
header.writeUInt32LE(2, 4);
header.writeUInt32LE(12 + body.length, 8);
fs.writeFileSync(out, Buffer.concat([header, body]));
console.log(`${out}: ${vertexCount} vertices, ${indices.length / 3} triangles`);
