//! The gallery's WebGPU check (`webgpu.html`): every variant of a build's
//! manifest compiled by the browser's own WebGPU — Dawn and Tint in
//! Chromium, not naga and wgpu — its shader module created, its
//! `getCompilationInfo()` read, its render pipeline (and its hoist
//! compute pipeline) created, every uncaptured error collected.
//!
//! The page fetches `manifest.json` and the WGSL files, so it is served
//! by any static file server (`python3 -m http.server` in the gallery's
//! directory); `?m=a,b` checks the builds in directories `a` and `b`
//! (default: `variants`, the build the gallery writes). It reports on the
//! page and, for tests, as console lines starting `GLAZE `; the last is
//! `GLAZE done`.
//!
//! A render pipeline's layout is the one glaze-runtime makes, built from
//! the manifest alone (docs/ARCHITECTURE.md, "The generated shader's
//! interface"): group 0 the frame (112 bytes) and each light binding
//! (uniform or read-only storage, its least size from the light struct's
//! stride) and the shadow buffers; group 1 `MaterialParams`, `Hoisted` and
//! each texture and sampler; group 2 the object (144 bytes); group 3 a
//! transparency form's. So the check holds glaze's declared interface —
//! every binding's type, visibility and least size — against what Tint
//! reads from the shader. Hoist compute pipelines use `layout: 'auto'`,
//! as the runtime's do. Vertex input is glaze's fixed interface: slot 0
//! position and normal (24 bytes), slot 1 the instance's two matrices
//! (128 bytes), slot 2 uv and tangent (24 bytes); colour targets per
//! fragment output form (`rgba16float`; two for the weighted forms that
//! write a second target, none for lists), `depth32float`.

/// The pipeline layouts glaze-runtime makes, in JavaScript, from a
/// manifest: shared by this page and the live view (`layouts.js`).
pub const LAYOUTS_SCRIPT: &str = include_str!("layouts.js");

/// The page.
pub const CHECK_PAGE: &str = r#"<!doctype html>
<html><head><meta charset="utf-8"><title>glaze: WebGPU check</title>
<style>body{font-family:sans-serif;background:#1e1f22;color:#ddd;margin:20px}pre{white-space:pre-wrap;color:#f28b82}</style>
</head><body><h1>glaze: every variant on this browser's WebGPU</h1>
<p id="status">checking…</p><pre id="errors"></pre>
<script src="layouts.js"></script>
<script>
const say = (s) => { console.log('GLAZE ' + s); };
const status = document.getElementById('status');
const done = (text, errors) => {
  status.textContent = text;
  document.getElementById('errors').textContent = errors.join('\n');
  document.body.dataset.done = 'yes';
  say(text);
  for (const e of errors.slice(0, 50)) say('error ' + e);
  say('done');
};
(async () => {
  if (!navigator.gpu) return done('unavailable: this browser has no WebGPU (navigator.gpu is missing)', []);
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) return done('unavailable: no WebGPU adapter', []);
  const device = await adapter.requestDevice();
  const errors = [];
  device.addEventListener('uncapturederror', (e) => errors.push('uncaptured: ' + e.error.message));
  const dirs = (new URLSearchParams(location.search).get('m') || 'variants').split(',');
  const f32x4 = (i) => ({format: 'float32x4', offset: 16 * i, shaderLocation: 2 + i});
  const buffers = [
    {arrayStride: 24, attributes: [{format: 'float32x3', offset: 0, shaderLocation: 0}, {format: 'float32x3', offset: 12, shaderLocation: 1}]},
    {arrayStride: 128, stepMode: 'instance', attributes: [0, 1, 2, 3, 4, 5, 6, 7].map(f32x4)},
    {arrayStride: 24, attributes: [{format: 'float32x2', offset: 0, shaderLocation: 10}, {format: 'float32x4', offset: 8, shaderLocation: 11}]},
  ];
  const targets = (form) => {
    if (form === 'list') return [];
    if (form === 'weighted:meshkin') return [{format: 'rgba16float'}];
    if (form.startsWith('weighted:')) return [{format: 'rgba16float'}, {format: 'rgba16float'}];
    return [{format: 'rgba16float'}];
  };
  const layouts = glazeLayouts(device);
  const modules = new Map();
  const module = async (path) => {
    if (modules.has(path)) return modules.get(path);
    const code = await (await fetch(path)).text();
    const m = device.createShaderModule({code, label: path});
    for (const msg of (await m.getCompilationInfo()).messages) {
      if (msg.type === 'error') errors.push(path + ':' + msg.lineNum + ':' + msg.linePos + ': ' + msg.message);
    }
    modules.set(path, m);
    return m;
  };
  let variants = 0, pipelines = 0;
  const jobs = [];
  const pipeline = (what, p) => jobs.push(p.then(() => { pipelines++; }, (e) => errors.push(what + ': ' + e.message)));
  for (const dir of dirs) {
    const manifest = await (await fetch(dir + '/manifest.json')).json();
    for (const v of manifest.variants) {
      variants++;
      const path = dir + '/' + v.wgsl;
      const m = await module(path);
      pipeline(path, device.createRenderPipelineAsync({
        label: path,
        layout: layouts.pipelineLayout(manifest, v),
        vertex: {module: m, entryPoint: v.entry_points.vertex, buffers},
        fragment: {module: m, entryPoint: v.entry_points.fragment, targets: targets(v.output)},
        depthStencil: {format: 'depth32float', depthWriteEnabled: true, depthCompare: 'less'},
        primitive: {cullMode: 'back'},
      }));
      if (v.hoist) {
        const h = dir + '/' + v.hoist.wgsl;
        pipeline(h, device.createComputePipelineAsync({label: h, layout: 'auto', compute: {module: await module(h), entryPoint: v.hoist.entry_point}}));
      }
    }
  }
  await Promise.all(jobs);
  const info = adapter.info || {};
  done('variants ' + variants + ' modules ' + modules.size + ' pipelines ' + pipelines + ' layouts ' + layouts.count() + ' errors ' + errors.length
    + ' adapter ' + (info.vendor || '?') + '/' + (info.architecture || '?'), errors);
})().catch((e) => done('failed: ' + e, [String(e)]));
</script></body></html>
"#;
