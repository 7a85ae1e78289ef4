// The browser benchmark: envmap's viewer page (?bench, on WebGPU and on WebGL2) against
// the same scene drawn by three.js (tests/web/bench/three.html), in the same headless
// Chromium, in interleaved rounds, with the floor every page pays: an empty canvas cleared
// and presented by plain WebGPU and by WebGL2 (tests/web/bench/empty.html; EMPTY=0 leaves
// it out). Each configuration gets a fresh browser (a cold profile and cache), so each
// run also gives the first picture: from navigation to the first frame shown. Prints each
// round, then the medians over rounds (the main thread's too: its time in each
// animation-frame callback) and the ratios to three.js; writes them as JSON.
//
// Run: node tests/web/bench.mjs DIST SKY_FACES_DIR [OUT.json]   (scripts/web-bench.sh does)
// Environment: ROUNDS (3), FRAMES (60), WARMUP (10), RAF seconds (5), SIZE (1280x720),
// VARIANTS: extra envmap pages to time, as "name:query" pairs separated by spaces, e.g.
// "no-layers:layers=0 sky-only:object=none" (each on WebGPU and WebGL2); THREE_VARIANTS,
// the same for the three.js page (its parts: "sky:object=0 object:sky=0 neither:sky=0&object=0");
// ONLY, a regular expression: only the configurations whose names match; EMPTY=0;
// PASSES=1: also the GPU time of each render pass of envmap's WebGPU pages, from timestamp
// queries the page's harness adds (tests/web/bench/passes.js), medians over the frames.

import { chromium } from "playwright-core";
import http from "node:http";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const [distArg, skyArg, outArg] = process.argv.slice(2);
if (!distArg || !skyArg) {
  console.error("usage: node tests/web/bench.mjs DIST SKY_FACES_DIR [OUT.json]");
  process.exit(2);
}
const dist = path.resolve(distArg), sky = path.resolve(skyArg);
const rounds = Number(process.env.ROUNDS || 3);
const frames = Number(process.env.FRAMES || 60), warmup = Number(process.env.WARMUP ?? 10);
const raf = Number(process.env.RAF ?? 5);
const size = process.env.SIZE || "1280x720";
const [w, h] = size.split("x").map(Number);
const pairs = (list) => (list || "").split(/\s+/).filter(Boolean).map((v) => v.split(":"));
const variants = pairs(process.env.VARIANTS), threeVariants = pairs(process.env.THREE_VARIANTS);

// /          envmap's build;  /three/     the three.js page;
// /three/build/  three.js itself (pinned in package.json);  /three/sky/  the cube faces.
const roots = [
  ["/three/build/", path.join(here, "node_modules/three/build")],
  ["/three/sky/", sky],
  ["/three/", path.join(here, "bench")],
  ["/", dist],
];
const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm", ".png": "image/png" };
const server = http.createServer((req, res) => {
  const url = new URL(req.url, "http://127.0.0.1");
  const [prefix, dir] = roots.find(([p]) => url.pathname.startsWith(p));
  let rel = path.normalize(url.pathname.slice(prefix.length)) || "";
  if (rel === "" || rel === ".") rel = prefix === "/three/" ? "three.html" : "index.html";
  const file = path.join(dir, rel);
  if (!file.startsWith(dir) || !fs.existsSync(file) || fs.statSync(file).isDirectory()) {
    res.writeHead(404).end();
    return;
  }
  res.writeHead(200, { "content-type": types[path.extname(file)] ?? "application/octet-stream" });
  fs.createReadStream(file).pipe(res);
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const base = `http://127.0.0.1:${server.address().port}`;

// As in e2e.mjs (../shared/notes/browser.md): WebGPU and WebGL2 both on SwiftShader.
const flags = [
  "--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
  "--disable-component-update", "--disable-sync",
  "--enable-unsafe-webgpu", "--enable-features=Vulkan", "--use-vulkan=swiftshader",
  "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
];

const common = `size=${size}&warmup=${warmup}&raf=${raf}`;
const configs = [
  ["three.js", `${base}/three/?frames=${frames}&${common}`, "threeBench"],
  ["envmap WebGPU", `${base}/?bench=${frames}&${common}`, "envmapBench"],
  ["envmap WebGL2", `${base}/?bench=${frames}&${common}&backend=webgl2`, "envmapBench"],
];
if (process.env.EMPTY !== "0") {
  configs.push(["empty canvas WebGPU", `${base}/three/empty.html?api=webgpu&frames=${frames}&${common}`, "emptyBench"]);
  configs.push(["empty canvas WebGL2", `${base}/three/empty.html?api=webgl2&frames=${frames}&${common}`, "emptyBench"]);
}
for (const [name, query] of threeVariants) {
  configs.push([`three.js ${name}`, `${base}/three/?frames=${frames}&${common}&${query}`, "threeBench"]);
}
for (const [name, query] of variants) {
  configs.push([`envmap WebGPU ${name}`, `${base}/?bench=${frames}&${common}&${query}`, "envmapBench"]);
  configs.push([`envmap WebGL2 ${name}`, `${base}/?bench=${frames}&${common}&${query}&backend=webgl2`, "envmapBench"]);
}

// ONLY: a regular expression; just the configurations whose names match run.
if (process.env.ONLY) {
  const only = new RegExp(process.env.ONLY);
  configs.splice(0, configs.length, ...configs.filter(([name]) => only.test(name)));
}

async function measure(url, key) {
  const browser = await chromium.launch({ executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", args: flags });
  const errors = [];
  try {
    const page = await browser.newPage({ viewport: { width: w, height: h } });
    page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
    page.on("pageerror", (e) => errors.push(String(e)));
    const passes = timePasses && key === "envmapBench" && !url.includes("backend=webgl2");
    if (passes) await page.addInitScript({ path: path.join(here, "bench/passes.js") });
    await page.goto(url);
    const budget = 60000 + (frames + warmup) * 2000 + raf * 3000;
    await page.waitForFunction((k) => window[k] || window.envmapError, key, { timeout: budget, polling: 250 });
    const r = await page.evaluate((k) => window[k] ?? { error: window.envmapError }, key);
    if (passes) r.gpu_passes = passMedians(await page.evaluate(() => window.gpuPasses ?? []));
    if (errors.length) r.console_errors = errors;
    return r;
  } finally {
    await browser.close();
  }
}

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b), n = s.length;
  return n % 2 ? s[n >> 1] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
};
const timePasses = process.env.PASSES === "1";
// The median of each label's times over a list of { label: ms } (a label missing from
// some is the median of those that have it).
const labelMedians = (list) => Object.fromEntries([...new Set(list.flatMap((o) => Object.keys(o)))]
  .map((l) => [l, median(list.filter((o) => l in o).map((o) => o[l]))]));
// Each pass's median GPU time and the frame's (all its passes), over the frames after the
// page's warm-up (its first frames compile pipelines and make the sky).
function passMedians(frames) {
  const timed = frames.slice(Math.floor(frames.length / 2));
  if (!timed.length) return null;
  const all = median(timed.map((f) => Object.values(f).reduce((a, b) => a + b, 0)));
  return { ms: { ...labelMedians(timed), "all passes": all }, frames: timed.length };
}
const passText = (p) =>
  Object.entries(p.ms).map(([l, ms]) => `${l} ${ms.toFixed(1)} ms`).join(", ") + ` (${p.frames} frames)`;
const results = Object.fromEntries(configs.map(([name]) => [name, []]));
let failed = false;
try {
  for (let round = 1; round <= rounds; round++) {
    for (const [name, url, key] of configs) {
      const r = await measure(url, key);
      results[name].push(r);
      if (r.error || r.console_errors) failed = true;
      console.log(`round ${round} ${name.padEnd(28)} ` + (r.error ? `FAILED: ${r.error}` :
        `median ${r.median_ms.toFixed(1)} ms  p95 ${r.p95_ms.toFixed(1)} ms  ` +
        `first picture ${r.first_picture_ms != null ? r.first_picture_ms.toFixed(0) : "-"} ms  ` +
        `rAF ${r.raf_ms ? r.raf_ms.toFixed(1) : "-"} ms (callback ${r.raf_cpu_ms != null ? r.raf_cpu_ms.toFixed(1) : "-"} ms)` +
        `${r.drawn_into_pass !== undefined ? `  into egui's pass ${r.drawn_into_pass}` : ""}  canvas ${r.canvas?.join("x")}  pixel ${JSON.stringify(r.pixel)}${r.samples !== undefined ? `  samples ${r.samples}` : ""}` +
        (r.gpu_passes ? `\n    GPU passes: ${passText(r.gpu_passes)}` : "") +
        (r.console_errors ? `  console errors: ${r.console_errors.join(" | ")}` : "")));
    }
  }
} finally {
  server.close();
}

const summary = {};
for (const [name] of configs) {
  const ok = results[name].filter((r) => !r.error);
  if (!ok.length) continue;
  summary[name] = {
    median_ms: median(ok.map((r) => r.median_ms)),
    p95_ms: median(ok.map((r) => r.p95_ms)),
    raf_ms: raf > 0 ? median(ok.map((r) => r.raf_ms)) : null,
    // The main thread's time in each animation-frame callback (each run's median).
    raf_cpu_ms: raf > 0 && ok.every((r) => r.raf_cpu_ms != null) ? median(ok.map((r) => r.raf_cpu_ms)) : null,
    // From navigation, cold (a fresh browser and profile each run); empty pages have none.
    first_picture_ms: ok.every((r) => r.first_picture_ms != null) ? median(ok.map((r) => r.first_picture_ms)) : null,
  };
  if (ok.every((r) => r.gpu_passes)) {
    summary[name].gpu_passes = {
      ms: labelMedians(ok.map((r) => r.gpu_passes.ms)),
      frames: ok.reduce((a, r) => a + r.gpu_passes.frames, 0),
    };
  }
}
const three = summary["three.js"];
console.log(`\n${size}, ${frames} frames a run (after ${warmup}), medians of ${rounds} interleaved rounds:`);
console.log("                              read-back frame     p95   rAF frame   frame rate vs three.js (read-back / rAF)   first picture   main thread");
for (const [name, s] of Object.entries(summary)) {
  const ratio = three ? `${(three.median_ms / s.median_ms).toFixed(2)}x / ${s.raf_ms ? (three.raf_ms / s.raf_ms).toFixed(2) + "x" : "-"}` : "";
  console.log(`${name.padEnd(28)} ${s.median_ms.toFixed(1).padStart(10)} ms ${s.p95_ms.toFixed(1).padStart(7)} ms ` +
    `${s.raf_ms ? s.raf_ms.toFixed(1).padStart(8) + " ms" : "      -   "}   ${ratio.padEnd(40)}` +
    `${s.first_picture_ms != null ? s.first_picture_ms.toFixed(0).padStart(6) + " ms" : "     -   "}` +
    `${s.raf_cpu_ms != null ? s.raf_cpu_ms.toFixed(1).padStart(10) + " ms" : ""}`);
}
for (const [name, s] of Object.entries(summary)) {
  if (s.gpu_passes) console.log(`GPU time a frame, ${name} (medians of the rounds' medians): ${passText(s.gpu_passes)}`);
}
if (outArg) fs.writeFileSync(outArg, JSON.stringify({ size, frames, warmup, rounds, summary, results }, null, 2));
process.exit(failed ? 1 : 0);
