// End-to-end test of the browser build in real headless Chromium (Debian's), once on
// WebGPU and once with WebGL2 forced. It checks that the page loads without console
// errors, that the canvas shows the sphere and the skybox (by pixels), and that setting
// F0 through the page's API (window.envmap, see crates/envmap-viewer/src/web.rs) changes
// the sphere the way the physics says: metal shows the environment behind the camera,
// dielectric its red base colour. Screenshots of both paths go to target/web-artifacts/.
//
// Run: node tests/web/e2e.mjs [dist-folder]   (after scripts/web-build.sh)

import { chromium } from "playwright-core";
import { PNG } from "pngjs";
import http from "node:http";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const dist = path.resolve(root, process.argv[2] ?? "dist");
const artifacts = path.join(root, "target/web-artifacts");
const chromiumPath = process.env.CHROMIUM ?? "/usr/bin/chromium";
fs.mkdirSync(artifacts, { recursive: true });
if (!fs.existsSync(path.join(dist, "index.html"))) {
  console.error(`no ${dist}/index.html: run scripts/web-build.sh first`);
  process.exit(1);
}

// A static server on loopback (a secure context, as WebGPU requires).
const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm" };
const server = http.createServer((req, res) => {
  const url = new URL(req.url, "http://127.0.0.1");
  const file = path.join(dist, url.pathname === "/" ? "index.html" : path.normalize(url.pathname));
  if (!file.startsWith(dist) || !fs.existsSync(file)) {
    res.writeHead(404).end();
    return;
  }
  res.writeHead(200, { "content-type": types[path.extname(file)] ?? "application/octet-stream" });
  fs.createReadStream(file).pipe(res);
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const base = `http://127.0.0.1:${server.address().port}/`;

// ../shared/notes/browser.md: the network is closed, and WebGPU on a canvas needs
// SwiftShader for both Vulkan and ANGLE (and no --disable-gpu).
const flags = [
  "--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
  "--disable-component-update", "--disable-sync",
  "--enable-unsafe-webgpu", "--enable-features=Vulkan", "--use-vulkan=swiftshader",
  "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
];

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const dist3 = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
let failures = 0;
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
};

async function state(page) {
  return JSON.parse(await page.evaluate(() => window.envmap.state()));
}

// Wait until the viewer has drawn `frames` more frames with `pred` true.
async function settle(page, pred = () => true, frames = 4, timeoutMs = 60000) {
  const start = Date.now();
  let s = await state(page);
  const target = s.frames + frames;
  while (Date.now() - start < timeoutMs) {
    await page.evaluate(() => window.envmap.redraw());
    s = await state(page);
    if (s.frames >= target && !s.loading && pred(s)) return s;
    await sleep(100);
  }
  throw new Error(`timed out waiting for the viewer: ${JSON.stringify(s)}`);
}

async function pixelAt(page, file, x, y) {
  const png = PNG.sync.read(await page.screenshot({ path: file }));
  const i = (Math.round(y) * png.width + Math.round(x)) * 4;
  return [png.data[i], png.data[i + 1], png.data[i + 2]];
}

async function run(mode) {
  console.log(`\n== ${mode}`);
  const browser = await chromium.launch({ executablePath: chromiumPath, headless: true, args: flags });
  const errors = [];
  try {
    const page = await browser.newPage({ viewport: { width: 1100, height: 700 } });
    page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(base + (mode === "webgl2" ? "?backend=webgl2" : ""));
    await page.waitForFunction(() => window.envmap || window.envmapError, null, { timeout: 90000 });
    const startError = await page.evaluate(() => window.envmapError ?? null);
    check(startError === null, `the viewer starts (${startError ?? "no error"})`);
    if (startError) return;

    // Every pixel, always: SwiftShader's frames would lower the automatic resolution, and
    // the pixel checks below want the full picture (the scale's own check is further on).
    await page.evaluate(() => window.envmap.setResolution(1, false));
    let s = await settle(page, (s) => s.env === "builtin:sky");
    const want = mode === "webgl2" ? "Gl" : "BrowserWebGpu";
    check(s.backend === want, `runs on ${want} (got ${s.backend})`);

    // Head-on, with the sphere filling the middle of the view.
    await page.evaluate(() => { window.envmap.setCamera(0, 10, 3.4); window.envmap.setF0(0.04); });
    s = await settle(page, (s) => Math.abs(s.f0 - 0.04) < 1e-6);
    const [vx, vy, vw, vh] = s.view;
    const centre = [vx + vw / 2, vy + vh / 2];
    const dielectric = await pixelAt(page, path.join(artifacts, `${mode}.png`), ...centre);
    const sky = await pixelAt(page, path.join(artifacts, `${mode}.png`), centre[0], vy + 12);
    const ground = await pixelAt(page, path.join(artifacts, `${mode}.png`), vx + 12, vy + vh - 12);
    check(sky[2] > sky[0] && sky[2] > 150, `the skybox shows sky at the top of the view ${JSON.stringify(sky)}`);
    check(Math.abs(ground[0] - ground[2]) < 60 && ground[2] < 200, `and ground at the bottom ${JSON.stringify(ground)}`);
    check(dielectric[0] > dielectric[2] + 50, `the dielectric sphere shows its red base colour ${JSON.stringify(dielectric)}`);

    await page.evaluate(() => window.envmap.setF0(1.0));
    s = await settle(page, (s) => Math.abs(s.f0 - 1) < 1e-6);
    const metal = await pixelAt(page, path.join(artifacts, `${mode}-metal.png`), ...centre);
    const behind = s.skyBehindCamera;
    check(
      dist3(metal, behind) < 0.5 * dist3(dielectric, behind),
      `metal shows the environment behind the camera ${JSON.stringify(behind)}: ` +
        `metal ${JSON.stringify(metal)}, dielectric ${JSON.stringify(dielectric)}`,
    );
    check(dist3(metal, behind) < 30, `metal's centre is that colour within 30 (off by ${dist3(metal, behind).toFixed(1)})`);

    // A click on the sphere inspects its ray: N, V, R, the face and F, as the method says.
    await page.mouse.click(centre[0] - 0.15 * vh, centre[1] - 0.1 * vh);
    s = await settle(page, (s) => s.probe !== null);
    const p = s.probe;
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const rByHand = p.n.map((x, k) => 2 * dot(p.n, p.v) * x - p.v[k]);
    check(
      p && dist3(rByHand, p.r) < 1e-4 && Math.abs(p.f - 1) < 1e-6 && /^[+-][XYZ]$/.test(p.face),
      `a click on the sphere inspects its ray: face ${p?.face}, cos θ ${p?.cosTheta?.toFixed(3)}, F ${p?.f}`,
    );
    await page.screenshot({ path: path.join(artifacts, `${mode}-inspect.png`) });
    await page.keyboard.press("Escape");
    s = await settle(page, (s) => s.probe === null);

    // The other controls drive the same state.
    await page.evaluate(() => window.envmap.setEnvMapping(false));
    s = await settle(page, (s) => s.envMapping === false);
    const off = await pixelAt(page, path.join(artifacts, `${mode}-no-envmap.png`), ...centre);
    check(off[0] > off[2] + 50, `environment mapping off brings the red back ${JSON.stringify(off)}`);
    // The room brings its local probe (box-projected reflections and sky); leaving it
    // for another environment turns the probe off.
    await page.evaluate(() => { window.envmap.setEnvMapping(true); window.envmap.loadEnvironment("builtin:room"); });
    s = await settle(page, (s) => s.env === "builtin:room");
    await page.screenshot({ path: path.join(artifacts, `${mode}-room.png`) });
    check(s.error === null && s.localProbe === true, `builtin:room loads box-projected (${s.error ?? "no error"}, local ${s.localProbe})`);
    // The comparison with the ray-traced truth runs in the page (no threads there): the
    // two lookups, the traced picture and each lookup's FLIP error picture, with its mean
    // error (envmap's own FLIP, in Rust, so the browser has it as the desktop does).
    await page.evaluate(() => window.envmap.compareWithTruth());
    s = await settle(page, (s) => s.truth !== null);
    await page.screenshot({ path: path.join(artifacts, `${mode}-truth.png`) });
    check(
      s.truth && !s.truth.error && s.truth.captions.length === 5 && s.truth.captions[2].startsWith("ray traced")
        && s.truth.captions[3].endsWith("FLIP error") && s.truth.lines.length === 2
        && s.truth.lines.every((l) => /mean FLIP 0\.\d+ over the picture/.test(l)),
      `the comparison with the ray-traced truth comes back with its FLIP errors (${JSON.stringify(s.truth)})`,
    );
    await page.evaluate(() => window.envmap.closeTruth());
    s = await settle(page, (s) => s.truth === null);
    await page.evaluate(() => window.envmap.loadEnvironment("builtin:debug"));
    s = await settle(page, (s) => s.env === "builtin:debug");
    await page.screenshot({ path: path.join(artifacts, `${mode}-debug.png`) });
    check(s.error === null, `builtin:debug loads (${s.error ?? "no error"})`);
    check(s.localProbe === false, `and reads the cube map as distant again`);
    // A second object, and the main one reflecting it through a dynamic cube map.
    await page.evaluate(() => { window.envmap.addObject("sphere"); window.envmap.setDynamic(true); });
    s = await settle(page, (s) => s.objects === 2 && s.dynamic === true);
    await page.evaluate(() => window.envmap.redraw());
    s = await settle(page, (s) => s.objects === 2);
    await page.screenshot({ path: path.join(artifacts, `${mode}-dynamic.png`) });
    check(s.error === null && s.dynamic === true, `two objects with dynamic reflections draw (${s.error ?? "no error"})`);
    await page.evaluate(() => window.envmap.setDynamic(false));

    // Dropped files (review findings of the hardening issue): sizes are checked against
    // the memory budget before anything is read, and the last drop wins, not the last
    // read to finish.
    const drop = (files) => page.evaluate((files) => {
      const dt = new DataTransfer();
      for (const [name, size, bytes] of files) {
        dt.items.add(new File([bytes ? new Uint8Array(bytes) : new Uint8Array(size)], name));
      }
      document.querySelector("canvas").dispatchEvent(new DragEvent("drop", { dataTransfer: dt, bubbles: true, cancelable: true }));
    }, files);
    await page.evaluate(() => window.envmap.setMemoryBudget(64 * 1024 * 1024));
    await drop([["huge.hdr", 80 * 1024 * 1024, null]]);
    s = await settle(page, (s) => s.error !== null);
    check(/huge\.hdr: 80 MiB in all, over the memory budget of 64 MiB/.test(s.error ?? ""), `a file over the budget is refused before it is read (${s.error})`);
    check(s.env === "builtin:debug", `and the environment on screen stays (${s.env})`);
    // A 48x36 horizontal cross, then (dropped first, read last) 40 MB of junk.
    const cross = new PNG({ width: 48, height: 36 });
    cross.data.fill(200);
    const crossBytes = Array.from(PNG.sync.write(cross));
    await drop([["slow.png", 40 * 1024 * 1024, null]]);
    // A frame between the drops, or the two arrive together as one set of files.
    await settle(page, () => true, 2);
    await drop([["cross.png", 0, crossBytes]]);
    s = await settle(page, (s) => s.env === "cross.png");
    await sleep(3000);
    s = await settle(page, (s) => s.env === "cross.png", 8);
    check(s.env === "cross.png" && s.error === null, `the last drop wins (${s.env}, ${s.error ?? "no error"})`);

    // Files that open (the teaching-tool issue): one click on "Open files…" shows the
    // browser's own chooser, with no box of ours over the canvas, and the file loads as
    // soon as it is chosen.
    s = await settle(page, () => true, 2);
    check(Array.isArray(s.openFiles), `the Open files… button is drawn (${JSON.stringify(s.openFiles)})`);
    // A person's click: the pointer arrives, a frame shows it over the button, then the
    // press and the release.
    await page.mouse.move(s.openFiles[0], s.openFiles[1]);
    await settle(page, () => true, 2);
    const [chooser] = await Promise.all([
      page.waitForEvent("filechooser", { timeout: 10000 }),
      (async () => { await page.mouse.down(); await sleep(60); await page.mouse.up(); })(),
    ]);
    check(chooser.isMultiple(), "one click shows the browser's chooser, for one file or six faces");
    const picked = new PNG({ width: 48, height: 36 });
    picked.data.fill(90);
    await chooser.setFiles([{ name: "picked.png", mimeType: "image/png", buffer: PNG.sync.write(picked) }]);
    s = await settle(page, (s) => s.env === "picked.png");
    check(s.env === "picked.png" && s.error === null, `the chosen file loads with no Ok to press (${s.env}, ${s.error ?? "no error"})`);
    const over = await page.evaluate(([x, y]) => document.elementFromPoint(x, y)?.tagName, s.openFiles);
    check(over === "CANVAS", `nothing is left over the canvas (${over})`);
    await page.screenshot({ path: path.join(artifacts, `${mode}-picked.png`) });

    // The bundled examples, fetched from beside the page.
    await page.evaluate(() => window.envmap.openExample("Creek (six JPEG faces)"));
    s = await settle(page, (s) => (s.env ?? "").includes("posx.jpg"));
    check(s.error === null, `the Creek example loads from examples/ (${s.env}, ${s.error ?? "no error"})`);

    // Save PNG: F12 downloads the view at its size, the picture on screen.
    await page.mouse.move(s.view[0] + s.view[2] / 2, s.view[1] + 20);
    const [download] = await Promise.all([
      page.waitForEvent("download", { timeout: 60000 }),
      page.keyboard.press("F12"),
    ]);
    const exported = path.join(artifacts, `${mode}-export.png`);
    await download.saveAs(exported);
    const png = PNG.sync.read(fs.readFileSync(exported));
    const [vx2, vy2, vw2, vh2] = s.view.map(Math.round);
    check(png.width === vw2 && png.height === vh2, `the PNG is the view's size (${png.width}x${png.height}, view ${vw2}x${vh2})`);
    const shown = PNG.sync.read(await page.screenshot({ clip: { x: vx2, y: vy2, width: vw2, height: vh2 } }));
    let diff = 0;
    for (let i = 0; i < png.data.length; i += 4) {
      for (let c = 0; c < 3; c++) diff += Math.abs(png.data[i + c] - shown.data[i + c]);
    }
    diff /= (png.data.length / 4) * 3;
    check(diff < 8, `and the picture on screen (mean difference ${diff.toFixed(2)} of 255)`);
    s = await settle(page, (s) => (s.status ?? "").startsWith("saved"));
    check(/saved envmap-\d+x\d+\.png/.test(s.status), `the status line says so (${s.status})`);

    // The resolution scale: half the pixels, filtered up, and the status line says so.
    await page.evaluate(() => window.envmap.setResolution(0.5, false));
    s = await settle(page, (s) => s.resolutionScale === 0.5);
    await page.screenshot({ path: path.join(artifacts, `${mode}-resolution-50.png`) });
    check(s.error === null, `the view draws at 50 % (${s.error ?? "no error"})`);
    await page.evaluate(() => window.envmap.setResolution(1, false));

    // A reflection probe, baked in the page on the GPU (the page reads no baked files):
    // left out with a note until then, then its cube, captured from the scene, lights the
    // mirror. In front of the sphere, its box holding it.
    await page.evaluate(() => { window.envmap.setF0(1.0); window.envmap.addProbe(0, 0, 2.5, 4); });
    s = await settle(page, (s) => s.probes === 1 && Math.abs(s.f0 - 1) < 1e-6);
    check(
      s.probesDrawn === false && /Bake probes here/.test(s.probeNote ?? ""),
      `an unbaked probe is left out with a note (${s.probeNote})`,
    );
    await pixelAt(page, path.join(artifacts, `${mode}-unprobed.png`), ...centre);
    await page.evaluate(() => window.envmap.bakeProbes());
    s = await settle(page, (s) => s.probesDrawn === true && s.bakingProbes === false);
    await pixelAt(page, path.join(artifacts, `${mode}-probe-baked.png`), ...centre);
    // The mirror's middle, a square half the view high: box-projected from the probe, its
    // reflections move (the middle pixel itself looks back along the probe's axis).
    const [a, b] = [`${mode}-unprobed.png`, `${mode}-probe-baked.png`]
      .map((f) => PNG.sync.read(fs.readFileSync(path.join(artifacts, f))));
    let moved = 0, inSquare = 0;
    const half = Math.round(vh / 4);
    for (let y = Math.round(centre[1]) - half; y < Math.round(centre[1]) + half; y++) {
      for (let x = Math.round(centre[0]) - half; x < Math.round(centre[0]) + half; x++) {
        const i = (y * a.width + x) * 4;
        moved += dist3([a.data[i], a.data[i + 1], a.data[i + 2]], [b.data[i], b.data[i + 1], b.data[i + 2]]) > 12;
        inSquare++;
      }
    }
    check(
      s.error === null && s.probeNote === null && moved > 0.2 * inSquare,
      `the probe bakes on the GPU in the page and lights the mirror (${s.probeNote ?? "no note"}; ` +
        `${(100 * moved / inSquare).toFixed(0)} % of the mirror's middle changed)`,
    );

    // The benchmark page (scripts/web-bench.sh runs it at length): a few frames, each
    // read back, on the default scene with the panel hidden; the read-back pixel is the
    // middle of the view, which the default camera fills with the red sphere.
    const bench = await browser.newPage({ viewport: { width: 400, height: 300 } });
    bench.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
    bench.on("pageerror", (e) => errors.push(String(e)));
    await bench.goto(base + `?bench=4&warmup=1&raf=1&size=320x240${mode === "webgl2" ? "&backend=webgl2" : ""}`);
    await bench.waitForFunction(() => window.envmapBench || window.envmapError, null, { timeout: 120000 });
    const r = await bench.evaluate(() => window.envmapBench ?? { error: window.envmapError });
    check(
      !r.error && r.frames === 4 && r.median_ms > 0 && r.p95_ms >= r.median_ms && r.raf_frames > 0,
      `the benchmark times 4 read-back frames (${r.error ?? `median ${r.median_ms?.toFixed(1)} ms, p95 ${r.p95_ms?.toFixed(1)} ms, rAF ${r.raf_ms?.toFixed(1)} ms`})`,
    );
    check(r.pixel && r.pixel[0] > r.pixel[2] + 30 && r.pixel[3] === 255, `its read-back pixel is the sphere's ${JSON.stringify(r.pixel)}`);
    check(JSON.stringify(r.canvas) === "[320,240]", `at the asked canvas size (${JSON.stringify(r.canvas)})`);
    // The default frame is layered: drawn straight into egui's pass, with no texture between.
    check(r.drawn_into_pass === true, `the view is drawn straight into egui's pass (${r.drawn_into_pass})`);
    await bench.screenshot({ path: path.join(artifacts, `${mode}-bench.png`) });
  } finally {
    check(errors.length === 0, `no console errors${errors.length ? ": " + errors.join(" | ") : ""}`);
    await browser.close();
  }
}

try {
  for (const mode of ["webgpu", "webgl2"]) {
    await run(mode);
  }
} catch (e) {
  console.error(e);
  failures++;
} finally {
  server.close();
}
console.log(`\nscreenshots in ${artifacts}`);
console.log(failures ? `${failures} check(s) failed` : "all browser checks passed");
process.exit(failures ? 1 : 0);
