// envmap's KTX2 files read by readers we did not write, and envmap's three.js convention
// checked against three.js itself.
//
// 1. `envmap convert` and `envmap bake` write KTX2 cube maps; the `ktx-parse` package
//    (the KTX2 parser three.js bundles) reads each: format, faces, levels and their byte
//    lengths, supercompression, the data format descriptor, the metadata.
// 2. In headless Chromium (WebGL2), three.js r187's KTX2Loader loads them (Zstandard
//    included), and three.js draws a mirror sphere in the skybox of the loaded cube from
//    envmap's default camera. envmap renders the same scene with `--convention threejs`;
//    the two pictures must agree, and envmap's own convention must not (it is the same
//    cube turned by 180 degrees about +Y). A file converted `--for threejs` must show in
//    three.js what envmap shows of the original.
//
// KTX2Loader r187 hands an uncompressed cube map back as a 2D DataTexture with the six
// faces one after another in each level's data; the page cuts that data into the six
// faces of a cube texture, as the loader itself does for compressed cube maps.
//
// Run: node tests/web/threejs-ktx2.mjs PATH/TO/envmap   (pictures in target/web-artifacts/)

import { chromium } from "playwright-core";
import { read as readKtx2, KHR_DF_TRANSFER_SRGB, KHR_DF_TRANSFER_LINEAR, KHR_SUPERCOMPRESSION_ZSTD } from "ktx-parse";
import { PNG } from "pngjs";
import { execFileSync } from "node:child_process";
import http from "node:http";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "../..");
const envmapBin = path.resolve(process.argv[2] ?? path.join(root, "target/debug/envmap"));
const artifacts = path.join(root, "target/web-artifacts");
const chromiumPath = process.env.CHROMIUM ?? "/usr/bin/chromium";
fs.mkdirSync(artifacts, { recursive: true });
const work = fs.mkdtempSync(path.join(os.tmpdir(), "envmap-ktx2-"));

let failures = 0;
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
};
const envmap = (...args) => execFileSync(envmapBin, args, { stdio: ["ignore", "ignore", "pipe"] });

// What envmap writes.
const W = 640, H = 360;
const files = {
  debug: path.join(work, "debug.ktx2"), // builtin:debug, 8-bit sRGB, full mip chain, zstd
  debugForThree: path.join(work, "debug-three.ktx2"), // the same, its faces turned for three.js
  sky: path.join(work, "sky.ktx2"), // builtin:sky as half floats, mip chain
  baked: path.join(work, "baked"), // envmap bake builtin:sky
};
envmap("convert", "builtin:debug", "--face-size", "128", "--mips", "--zstd", "--out", files.debug);
envmap("convert", "builtin:debug", "--face-size", "128", "--mips", "--for", "threejs", "--out", files.debugForThree);
envmap("convert", "builtin:sky", "--face-size", "128", "--mips", "--format", "rgba16f", "--out", files.sky);
envmap("bake", "builtin:sky", "--face-size", "128", "--zstd", "--out", files.baked);
envmap("bake", "builtin:sky", "--face-size", "128", "--format", "rgb9e5", "--out", files.baked + "-9e5");

// 1. ktx-parse. It hands NUL-terminated values back as strings, others as bytes.
const text = (v) => (typeof v === "string" ? v : new TextDecoder().decode(v ?? new Uint8Array())).replace(/\0$/, "");
const VK = { R8G8B8A8_SRGB: 43, R16G16B16A16_SFLOAT: 97, E5B9G9R9_UFLOAT_PACK32: 123 };
function parsed(file, want) {
  const c = readKtx2(new Uint8Array(fs.readFileSync(file)));
  const name = path.relative(work, file);
  const dfd = c.dataFormatDescriptor[0];
  const texel = { [VK.R8G8B8A8_SRGB]: 4, [VK.R16G16B16A16_SFLOAT]: 8, [VK.E5B9G9R9_UFLOAT_PACK32]: 4 }[c.vkFormat];
  const sizesOk = c.levels.every((l, i) => {
    const n = Math.max(1, c.pixelWidth >> i);
    return l.uncompressedByteLength === 6 * n * n * texel &&
      (c.supercompressionScheme === KHR_SUPERCOMPRESSION_ZSTD || l.levelData.byteLength === l.uncompressedByteLength);
  });
  const writer = text(c.keyValue.KTXwriter);
  check(
    c.vkFormat === want.vkFormat && c.faceCount === 6 && c.pixelWidth === want.size && c.pixelHeight === want.size &&
      c.pixelDepth === 0 && c.layerCount === 0 && c.levels.length === want.levels &&
      (c.supercompressionScheme === KHR_SUPERCOMPRESSION_ZSTD) === want.zstd && sizesOk &&
      dfd.transferFunction === (want.vkFormat === VK.R8G8B8A8_SRGB ? KHR_DF_TRANSFER_SRGB : KHR_DF_TRANSFER_LINEAR) &&
      writer.startsWith("envmap "),
    `ktx-parse reads ${name}: vkFormat ${c.vkFormat}, ${c.pixelWidth}x${c.pixelHeight}x${c.faceCount} faces, ` +
      `${c.levels.length} levels, supercompression ${c.supercompressionScheme}, transfer ${dfd.transferFunction}, ` +
      `writer "${writer}"`,
  );
  return c;
}
parsed(files.debug, { vkFormat: VK.R8G8B8A8_SRGB, size: 128, levels: 8, zstd: true });
parsed(files.sky, { vkFormat: VK.R16G16B16A16_SFLOAT, size: 128, levels: 8, zstd: false });
const spec = parsed(path.join(files.baked, "specular.ktx2"), { vkFormat: VK.R16G16B16A16_SFLOAT, size: 128, levels: 7, zstd: true });
parsed(path.join(files.baked, "diffuse.ktx2"), { vkFormat: VK.R16G16B16A16_SFLOAT, size: 32, levels: 6, zstd: true });
parsed(path.join(files.baked + "-9e5", "specular.ktx2"), { vkFormat: VK.E5B9G9R9_UFLOAT_PACK32, size: 128, levels: 7, zstd: false });
const roughness = text(spec.keyValue["envmap.roughness"]);
check(/i \/ 6/.test(roughness), `the specular chain says how its levels map to roughness ("${roughness}")`);

// 2. three.js in Chromium.
const page = `<!doctype html><html><body style="margin:0">
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
<script type="module">
import * as THREE from "three";
import { KTX2Loader } from "three/addons/loaders/KTX2Loader.js";
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setSize(${W}, ${H});
renderer.outputColorSpace = THREE.SRGBColorSpace;
renderer.toneMapping = THREE.NoToneMapping;
document.body.appendChild(renderer.domElement);
const loader = new KTX2Loader().detectSupport(renderer);
// envmap's default camera: yaw 25, pitch 18, distance 3.4, vertical fov 50.
const yaw = 25 * Math.PI / 180, pitch = 18 * Math.PI / 180, d = 3.4;
const camera = new THREE.PerspectiveCamera(50, ${W} / ${H}, 0.05, 100);
camera.position.set(d * Math.cos(pitch) * Math.sin(yaw), d * Math.sin(pitch), d * Math.cos(pitch) * Math.cos(yaw));
camera.lookAt(0, 0, 0);
window.draw = async (url, levels) => {
  const flat = await loader.loadAsync(url);
  const mips = flat.mipmaps.slice(0, levels ?? flat.mipmaps.length);
  const faces = [0, 1, 2, 3, 4, 5].map((f) => ({
    width: flat.image.width, height: flat.image.height,
    mipmaps: mips.map((m) => {
      const n = m.data.length / 6;
      return { data: m.data.subarray(f * n, (f + 1) * n), width: m.width, height: m.height };
    }),
  }));
  const cube = new THREE.CompressedCubeTexture(faces, THREE.RGBAFormat, flat.type);
  cube.colorSpace = flat.colorSpace;
  cube.minFilter = mips.length > 1 ? THREE.LinearMipmapLinearFilter : THREE.LinearFilter;
  cube.magFilter = THREE.LinearFilter;
  cube.generateMipmaps = false;
  cube.needsUpdate = true;
  const scene = new THREE.Scene();
  scene.background = cube;
  scene.add(new THREE.Mesh(new THREE.SphereGeometry(1, 64, 32), new THREE.MeshBasicMaterial({ envMap: cube })));
  renderer.render(scene, camera);
  return { type: flat.type, colorSpace: flat.colorSpace, levels: mips.length, isCube: cube.isCubeTexture };
};
window.ready = true;
</script></body></html>`;

const threeDir = path.join(here, "node_modules/three");
const server = http.createServer((req, res) => {
  const url = new URL(req.url, "http://127.0.0.1");
  let file = null;
  if (url.pathname === "/favicon.ico") {
    res.writeHead(204).end();
    return;
  }
  if (url.pathname === "/") {
    res.writeHead(200, { "content-type": "text/html" }).end(page);
    return;
  }
  if (url.pathname.startsWith("/three/")) file = path.join(threeDir, path.normalize(url.pathname.slice(7)));
  if (url.pathname.startsWith("/files/")) file = path.join(work, path.normalize(url.pathname.slice(7)));
  if (!file || !(file.startsWith(threeDir) || file.startsWith(work)) || !fs.existsSync(file)) {
    res.writeHead(404).end();
    return;
  }
  const type = file.endsWith(".js") ? "text/javascript" : "application/octet-stream";
  res.writeHead(200, { "content-type": type });
  fs.createReadStream(file).pipe(res);
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const base = `http://127.0.0.1:${server.address().port}/`;

const flags = [
  "--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
  "--disable-component-update", "--disable-sync", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
];

// Mean and 99th percentile of the per-pixel largest channel difference, in 8-bit codes.
function difference(a, b) {
  const d = [];
  for (let i = 0; i < a.data.length; i += 4) {
    d.push(Math.max(Math.abs(a.data[i] - b.data[i]), Math.abs(a.data[i + 1] - b.data[i + 1]), Math.abs(a.data[i + 2] - b.data[i + 2])));
  }
  d.sort((x, y) => x - y);
  return { mean: d.reduce((s, x) => s + x, 0) / d.length, p99: d[Math.floor(d.length * 0.99)] };
}

const browser = await chromium.launch({ executablePath: chromiumPath, headless: true, args: flags });
const errors = [];
try {
  const tab = await browser.newPage({ viewport: { width: W, height: H } });
  tab.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  tab.on("pageerror", (e) => errors.push(String(e)));
  await tab.goto(base);
  await tab.waitForFunction(() => window.ready, null, { timeout: 60000 });
  const cases = [
    { name: "debug", url: "files/debug.ktx2", env: files.debug },
    // Made with --for threejs: three.js now shows what envmap shows of the original.
    { name: "debug-for-threejs", url: "files/debug-three.ktx2", env: files.debug, swap: true },
    { name: "sky-rgba16f", url: "files/sky.ktx2", env: files.sky },
    // The baked chain's levels are roughness steps, not a mip chain: level 0 is the mirror,
    // compared with envmap's picture of the environment it was baked from.
    { name: "baked-specular", url: "files/baked/specular.ktx2", env: "builtin:sky", levels: 1 },
  ];
  for (const c of cases) {
    const info = await tab.evaluate(([url, levels]) => window.draw(url, levels), [c.url, c.levels]);
    const shot = path.join(artifacts, `threejs-${c.name}.png`);
    await tab.locator("canvas").screenshot({ path: shot });
    const three = PNG.sync.read(fs.readFileSync(shot));
    const render = (convention) => {
      const out = path.join(artifacts, `envmap-${c.name}-${convention}.png`);
      envmap("render", "--env", c.env, "--face-size", "128", "--f0", "metal", "--size", `${W}x${H}`, "--convention", convention, "--out", out, "--force");
      return PNG.sync.read(fs.readFileSync(out));
    };
    const same = difference(three, render(c.swap ? "envmap" : "threejs"));
    const turned = difference(three, render(c.swap ? "threejs" : "envmap"));
    check(info.isCube, `${c.name}: KTX2Loader loaded it (${JSON.stringify(info)})`);
    const how = c.swap ? "envmap's own convention, on the original file," : "envmap --convention threejs";
    // envmap filters each lookup over the pixel's footprint, half a level sharper than
    // three.js's trilinear lookup: on the debug cube's grid lines in the mirror sphere
    // one pixel in a hundred differs by up to 40 codes. The turned cube differs by 150.
    check(
      same.mean < 3 && same.p99 < 56,
      `${c.name}: ${how} draws three.js's picture (mean ${same.mean.toFixed(2)}, p99 ${same.p99} of 255)`,
    );
    // builtin:sky is nearly the same turned by a half turn (its ground lines cross at the
    // origin); only the sun and the stripes move, so the margin there is smaller.
    check(
      turned.mean > 3 * same.mean,
      `${c.name}: and the other convention does not (mean ${turned.mean.toFixed(2)}: the cube turned by 180 degrees)`,
    );
  }
} finally {
  check(errors.length === 0, `no console errors${errors.length ? ": " + errors.join(" | ") : ""}`);
  await browser.close();
  server.close();
  fs.rmSync(work, { recursive: true, force: true });
}
console.log(`\npictures in ${artifacts}`);
console.log(failures ? `${failures} check(s) failed` : "all KTX2 and three.js checks passed");
process.exit(failures ? 1 : 0);
