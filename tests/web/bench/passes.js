// GPU time of each render pass, for the benchmark's PASSES=1 (tests/web/bench.mjs injects
// this into WebGPU pages before they load): the device is asked for with timestamp
// queries, every render pass that has no timestamps of its own gets a pair, and each
// submitted frame's are read back into window.gpuPasses as { "pass label": ms, ... }.
// Chromium rounds timestamps to 0.1 ms. The page's own code is unchanged; only the
// passes' descriptors and one query resolve and copy a frame are added.
(() => {
  if (!window.GPUAdapter) return;
  window.gpuPasses = [];
  let device = null;
  const requestDevice = GPUAdapter.prototype.requestDevice;
  GPUAdapter.prototype.requestDevice = function (desc = {}) {
    const features = [...(desc.requiredFeatures || [])];
    if (this.features.has("timestamp-query") && !features.includes("timestamp-query")) features.push("timestamp-query");
    return requestDevice.call(this, { ...desc, requiredFeatures: features }).then((d) => { device = d; return d; });
  };
  const perEncoder = new WeakMap();
  const beginRenderPass = GPUCommandEncoder.prototype.beginRenderPass;
  GPUCommandEncoder.prototype.beginRenderPass = function (desc) {
    if (device && device.features.has("timestamp-query") && !desc.timestampWrites) {
      let e = perEncoder.get(this);
      if (!e) perEncoder.set(this, (e = { set: device.createQuerySet({ type: "timestamp", count: 32 }), labels: [] }));
      const i = e.labels.length;
      if (i < 16) {
        e.labels.push(desc.label || "unlabelled");
        desc = { ...desc, timestampWrites: { querySet: e.set, beginningOfPassWriteIndex: 2 * i, endOfPassWriteIndex: 2 * i + 1 } };
      }
    }
    return beginRenderPass.call(this, desc);
  };
  const pending = new WeakMap();
  const finish = GPUCommandEncoder.prototype.finish;
  GPUCommandEncoder.prototype.finish = function (...args) {
    const e = perEncoder.get(this);
    if (!e || !e.labels.length) return finish.apply(this, args);
    const bytes = e.labels.length * 16;
    const resolved = device.createBuffer({ size: bytes, usage: GPUBufferUsage.QUERY_RESOLVE | GPUBufferUsage.COPY_SRC });
    const read = device.createBuffer({ size: bytes, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
    this.resolveQuerySet(e.set, 0, e.labels.length * 2, resolved, 0);
    this.copyBufferToBuffer(resolved, 0, read, 0, bytes);
    const buffer = finish.apply(this, args);
    pending.set(buffer, { read, resolved, labels: e.labels, set: e.set });
    return buffer;
  };
  // One entry a submit: the passes of all its command buffers.
  const submit = GPUQueue.prototype.submit;
  GPUQueue.prototype.submit = function (buffers) {
    const r = submit.call(this, buffers);
    const reads = [...buffers].map((b) => pending.get(b)).filter(Boolean).map((p) =>
      p.read.mapAsync(GPUMapMode.READ).then(() => {
        const t = new BigUint64Array(p.read.getMappedRange().slice(0));
        for (const x of [p.read, p.resolved, p.set]) x.destroy();
        return p.labels.map((l, i) => [l, Number(t[2 * i + 1] - t[2 * i]) / 1e6]);
      }));
    if (reads.length) {
      Promise.all(reads).then((lists) => {
        const frame = {};
        for (const [l, ms] of lists.flat()) frame[l] = (frame[l] || 0) + ms;
        window.gpuPasses.push(frame);
      }, () => {});
    }
    return r;
  };
})();
