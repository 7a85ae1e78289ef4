// The benchmark's two timings, shared by the pages of tests/web/bench/ (envmap's own page,
// crates/envmap-viewer/web/index.html, times itself the same way):
// - readBackFrames: frames inside requestAnimationFrame, each waited for by a one-pixel
//   read-back before the next starts; median and p95 of draw plus read-back.
// - animationFrames: frames counted under requestAnimationFrame with a redraw every frame,
//   after a second's run-in, as a user sees them; and the main thread's time in each
//   callback.

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const nextFrame = () => new Promise((r) => requestAnimationFrame(r));

// `draw()` draws a frame, `read()` waits for its middle pixel and returns it.
export async function readBackFrames(draw, read, frames, warmup) {
  const times = [];
  let pixel = null;
  for (let i = 0; i < warmup + frames; i++) {
    await nextFrame();
    const t0 = performance.now();
    draw();
    pixel = await read();
    if (i >= warmup) times.push(performance.now() - t0);
  }
  times.sort((a, b) => a - b);
  const n = times.length;
  return {
    frames: n,
    median_ms: n % 2 ? times[n >> 1] : 0.5 * (times[n / 2 - 1] + times[n / 2]),
    p95_ms: times[Math.min(n, Math.ceil(0.95 * n)) - 1],
    min_ms: times[0],
    max_ms: times[n - 1],
    pixel,
  };
}

export async function animationFrames(draw, seconds) {
  let count = 0, going = true, cpu = null;
  const loop = () => {
    if (!going) return;
    const t = performance.now();
    draw();
    if (cpu) cpu.push(performance.now() - t);
    count++;
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
  await sleep(1000);
  const c0 = count, t0 = performance.now();
  cpu = [];
  await sleep(seconds * 1000);
  const c1 = count, t1 = performance.now();
  going = false;
  cpu.sort((a, b) => a - b);
  return {
    raf_frames: c1 - c0,
    raf_ms: (t1 - t0) / Math.max(1, c1 - c0),
    // The main thread's time in each frame's callback, as envmap's page reports it.
    raf_cpu_ms: cpu.length ? cpu[cpu.length >> 1] : null,
  };
}
