// glaze gallery, live: each material's preview scene drawn on this
// browser's WebGPU with the build's own variants (variants/manifest.json),
// looked up by the runtime's key fields; its buffers written with the
// runtime's layouts (frame 112 bytes, object 144, lights by the manifest's
// struct layouts, MaterialParams by its offsets). Hoisted values are
// evaluated by the variant's hoist compute shader, as the runtime does.
// Each case is compared with glaze's own render of it (live/*.png).
// Console lines starting `GLAZE ` report for tests; the last is `GLAZE done`.
(async () => {
  const say = (s) => console.log('GLAZE ' + s);
  const note = (section, text) => {
    const p = document.createElement('p');
    p.className = 'live-note';
    p.textContent = text;
    section.querySelector('h2').after(p);
  };
  const sections = [...document.querySelectorAll('section[id]')];
  if (!navigator.gpu) {
    for (const s of sections) note(s, 'Live view: this browser has no WebGPU (navigator.gpu is missing); the still images are glaze\'s.');
    say('unavailable: no navigator.gpu'); say('done'); return;
  }
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) {
    for (const s of sections) note(s, 'Live view: no WebGPU adapter; the still images are glaze\'s.');
    say('unavailable: no adapter'); say('done'); return;
  }
  const device = await adapter.requestDevice();
  const errors = [];
  device.addEventListener('uncapturederror', (e) => errors.push(e.error.message));
  const [manifest, live] = await Promise.all([
    fetch('variants/manifest.json').then((r) => r.json()),
    fetch('live/scenes.json').then((r) => r.json()),
  ]);
  const layouts = glazeLayouts(device);
  const U = GPUBufferUsage;
  const buf = (data, usage) => {
    const b = device.createBuffer({size: Math.max(16, Math.ceil(data.byteLength / 16) * 16), usage: usage | U.COPY_DST});
    device.queue.writeBuffer(b, 0, data);
    return b;
  };
  // Meshes: slot 0 position and normal, slot 2 uv and tangent, u32 indices.
  const meshes = {};
  for (const [name, m] of Object.entries(live.meshes)) {
    const n = m.positions.length / 3;
    const s0 = new Float32Array(n * 6), s2 = new Float32Array(n * 6);
    for (let i = 0; i < n; i++) {
      s0.set(m.positions.slice(3 * i, 3 * i + 3), 6 * i); s0.set(m.normals.slice(3 * i, 3 * i + 3), 6 * i + 3);
      s2.set(m.uvs.slice(2 * i, 2 * i + 2), 6 * i); s2.set(m.tangents.slice(4 * i, 4 * i + 4), 6 * i + 2);
    }
    meshes[name] = {s0: buf(s0, U.VERTEX), s2: buf(s2, U.VERTEX), index: buf(new Uint32Array(m.indices), U.INDEX), count: m.indices.length};
  }
  const f32x4 = (i) => ({format: 'float32x4', offset: 16 * i, shaderLocation: 2 + i});
  const vertexBuffers = [
    {arrayStride: 24, attributes: [{format: 'float32x3', offset: 0, shaderLocation: 0}, {format: 'float32x3', offset: 12, shaderLocation: 1}]},
    {arrayStride: 128, stepMode: 'instance', attributes: [0, 1, 2, 3, 4, 5, 6, 7].map(f32x4)},
    {arrayStride: 24, attributes: [{format: 'float32x2', offset: 0, shaderLocation: 10}, {format: 'float32x4', offset: 8, shaderLocation: 11}]},
  ];
  // The display encoding: library.toml's `srgb` (encode_srgb), from the
  // frame's linear f32 values into 8-bit codes.
  const encodeModule = device.createShaderModule({code: `
@group(0) @binding(0) var src: texture_2d<f32>;
@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
  let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
  return vec4<f32>(p * 2.0 - 1.0, 0.0, 1.0);
}
fn encode_srgb(c: vec3<f32>) -> vec3<f32> {
  let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
  let curve = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
  return select(curve, 12.92 * x, x <= vec3<f32>(0.0031308));
}
@fragment fn fs(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
  return vec4<f32>(encode_srgb(textureLoad(src, vec2<i32>(p.xy), 0).rgb), 1.0);
}`});
  const encoders = {};
  const encoder = (format) => encoders[format] ||= device.createRenderPipeline({
    layout: 'auto', vertex: {module: encodeModule, entryPoint: 'vs'},
    fragment: {module: encodeModule, entryPoint: 'fs', targets: [{format}]}, primitive: {topology: 'triangle-list'},
  });
  const modules = new Map(), pipelines = new Map(), hoists = new Map();
  const module = async (path) => {
    if (!modules.has(path)) {
      const m = device.createShaderModule({code: await (await fetch(path)).text(), label: path});
      for (const msg of (await m.getCompilationInfo()).messages) if (msg.type === 'error') errors.push(path + ': ' + msg.message);
      modules.set(path, m);
    }
    return modules.get(path);
  };
  const pipeline = async (v) => {
    const path = 'variants/' + v.wgsl;
    if (!pipelines.has(path)) {
      const m = await module(path);
      pipelines.set(path, await device.createRenderPipelineAsync({
        layout: layouts.pipelineLayout(manifest, v),
        vertex: {module: m, entryPoint: v.entry_points.vertex, buffers: vertexBuffers},
        fragment: {module: m, entryPoint: v.entry_points.fragment, targets: [{format: 'rgba16float'}]},
        depthStencil: {format: 'depth32float', depthWriteEnabled: true, depthCompare: 'less'},
        primitive: {cullMode: 'back'},
      }));
    }
    return pipelines.get(path);
  };
  const hoist = async (v) => {
    const path = 'variants/' + v.hoist.wgsl;
    if (!hoists.has(path)) {
      hoists.set(path, await device.createComputePipelineAsync({layout: 'auto', compute: {module: await module(path), entryPoint: v.hoist.entry_point}}));
    }
    return hoists.get(path);
  };
  // The variant of `m` at these feature values and light counts: the
  // runtime's key fields, in the manifest's spelling.
  // Exact counts first; else, as the runtime falls back, the variant
  // with every one of these configurations dynamic.
  const lookup = (m, features, counts) => {
    const of = (want) => manifest.variants.find((v) => v.material === m.name
      && v.output === 'opaque' && v.workflow === 'linear'
      && m.features.every((f) => String(v.features[f.name]) === String(features[f.name]))
      && Object.keys(v.light_configs).length === Object.keys(counts).length
      && Object.keys(counts).every((c) => v.light_configs[c] === want(c)));
    return of((c) => counts[c]) || of(() => 'dynamic');
  };
  const record = (name) => manifest.materials.find((r) => r.name === name);
  // The light counts the build has for `m` at these features, per
  // configuration ("point 0–4"), for a control set beyond them.
  const covered = (m, features) => {
    const range = {};
    for (const v of manifest.variants) {
      if (v.material !== m.name || !m.features.every((f) => String(v.features[f.name]) === String(features[f.name]))) continue;
      for (const c of new Set([...Object.keys(v.light_configs), ...m.pool.map((l) => l.config)])) {
        const n = v.light_configs[c] || 0;
        range[c] = range[c] ? [Math.min(range[c][0], n), Math.max(range[c][1], n)] : [n, n];
      }
    }
    const text = Object.entries(range).map(([c, [a, b]]) => c + ' ' + (a === b ? a : a + '–' + b)).join(', ');
    return text || 'no variant of these features';
  };
  // The camera as glam builds it: look_at_rh and perspective_rh (depth in
  // [0, 1]), in f64, column-major like the frame's view_proj.
  const sub = (a, b) => a.map((x, i) => x - b[i]);
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const unit = (a) => { const l = Math.hypot(...a); return a.map((x) => x / l); };
  const viewProj = (c, eye, aspect) => {
    const f = unit(sub(c.target, eye)), s = unit(cross(f, c.up)), u = cross(s, f);
    const view = [s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, -dot(s, eye), -dot(u, eye), dot(f, eye), 1];
    const half = 0.5 * c.fov_y_degrees * Math.PI / 180;
    const h = Math.cos(half) / Math.sin(half), w = h / aspect, r = c.far / (c.near - c.far);
    const proj = [w, 0, 0, 0, 0, h, 0, 0, 0, 0, r, -1, 0, 0, r * c.near, 0];
    const out = new Array(16).fill(0);
    for (let col = 0; col < 4; col++) for (let row = 0; row < 4; row++) {
      for (let k = 0; k < 4; k++) out[4 * col + row] += proj[4 * k + row] * view[4 * col + k];
    }
    return out;
  };
  // The eye turned about the target: `yaw` about the camera's up, `pitch`
  // towards it (held short of the pole), both in degrees.
  const orbit = (m, yaw, pitch) => {
    const c = m.camera, d = sub(c.position, c.target), r = Math.hypot(...d);
    const up = unit(c.up), el0 = Math.asin(Math.max(-1, Math.min(1, dot(d, up) / r)));
    // A frame about `up`: `a` the eye's direction in the horizontal plane.
    const flat = sub(d, up.map((x) => x * dot(d, up)));
    const a = Math.hypot(...flat) > 1e-9 * r ? unit(flat) : unit(cross(up, [1, 0, 0]));
    const b = cross(up, a);
    const el = Math.max(-89, Math.min(89, el0 * 180 / Math.PI + pitch)) * Math.PI / 180, az = yaw * Math.PI / 180;
    const dir = [0, 1, 2].map((i) => Math.cos(el) * (Math.cos(az) * a[i] + Math.sin(az) * b[i]) + Math.sin(el) * up[i]);
    const eye = c.target.map((t, i) => t + r * dir[i]);
    return {eye, view_proj: viewProj(c, eye, m.width / m.height)};
  };
  // The first n lights of each configuration of the pool, in its order.
  const poolLights = (m, counts) => {
    const seen = {};
    return m.pool.filter((l) => (seen[l.config] = (seen[l.config] || 0) + 1) <= (counts[l.config] || 0));
  };
  const poolCounts = (lights) => { const n = {}; for (const l of lights) n[l.config] = (n[l.config] || 0) + 1; return n; };
  // Draws `m` with its parameter values `params` (name → numbers), its
  // features and lights; returns the rgba16float frame or why not.
  const draw = async (m, params, features, lights, camera) => {
    // The configurations the material's variants take (a material that
    // takes no lights has variants without any, whatever the scene has).
    const taken = new Set(manifest.variants.filter((v) => v.material === m.name).flatMap((v) => Object.keys(v.light_configs)));
    const counts = {};
    for (const l of lights) if (taken.has(l.config)) counts[l.config] = (counts[l.config] || 0) + 1;
    const v = lookup(m, features, counts);
    if (!v) return {why: 'not built: ' + JSON.stringify(features) + ' with ' + JSON.stringify(counts) + ' (the build has ' + covered(m, features) + ')'};
    const rec = record(m.name);
    const frame = new ArrayBuffer(112);
    new Float32Array(frame, 0, 16).set(camera ? camera.view_proj : m.view_proj);
    new Float32Array(frame, 64, 3).set(camera ? camera.eye : m.eye);
    // This draw's buffers and textures, freed once it is submitted (the
    // frame, `color`, is the caller's).
    const made = [];
    const tmp = (r) => { made.push(r); return r; };
    const frameBuf = tmp(buf(frame, U.UNIFORM));
    const entries0 = [{binding: 0, resource: {buffer: frameBuf}}];
    for (const b of v.light_bindings) {
      const layout = manifest.light_layouts.find((l) => l.kind === b.kind);
      const ordered = b.configs.flatMap((c) => lights.filter((l) => l.config === c));
      const base = b.dynamic ? b.lights_offset : 0;
      const data = new ArrayBuffer(Math.max(16, base + Math.max(1, ordered.length) * layout.stride));
      if (b.dynamic) new Uint32Array(data, 0, b.configs.length).set(b.configs.map((c) => counts[c] || 0));
      ordered.forEach((l, i) => {
        for (const [name, offset, n] of layout.fields) {
          new Float32Array(data, base + i * layout.stride + offset, n).set(l.fields[name] || new Array(n).fill(0));
        }
      });
      entries0.push({binding: b.binding, resource: {buffer: tmp(buf(data, b.dynamic ? U.STORAGE : U.UNIFORM))}});
    }
    const paramBytes = new ArrayBuffer(Math.max(16, rec.params_size));
    for (const p of rec.params) new Float32Array(paramBytes, p.offset, p.size / 4).set(params[p.name]);
    const paramBuf = tmp(buf(paramBytes, U.UNIFORM));
    const pipe = await pipeline(v);
    const entries1 = [];
    if (rec.params_size > 0) entries1.push({binding: 0, resource: {buffer: paramBuf}});
    const enc = device.createCommandEncoder();
    if (v.hoist) {
      const h = await hoist(v);
      const size = Math.max(16, v.hoist.size);
      const storage = tmp(device.createBuffer({size, usage: U.STORAGE | U.COPY_SRC}));
      const uniform = tmp(device.createBuffer({size, usage: U.UNIFORM | U.COPY_DST}));
      const he = [{binding: 1, resource: {buffer: storage}}];
      if (rec.params_size > 0) he.unshift({binding: 0, resource: {buffer: paramBuf}});
      const pass = enc.beginComputePass();
      pass.setPipeline(h);
      pass.setBindGroup(0, device.createBindGroup({layout: h.getBindGroupLayout(0), entries: he}));
      pass.dispatchWorkgroups(1);
      pass.end();
      enc.copyBufferToBuffer(storage, 0, uniform, 0, size);
      entries1.push({binding: 1, resource: {buffer: uniform}});
    }
    for (const t of (v.textures || [])) {
      const d = m.textures[t.name];
      const tex = tmp(device.createTexture({size: [1, 1], format: d.color_space === 'srgb' ? 'rgba8unorm-srgb' : 'rgba8unorm', usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST}));
      device.queue.writeTexture({texture: tex}, new Uint8Array(d.codes), {bytesPerRow: 4}, [1, 1]);
      const filter = d.filter === 'nearest' ? 'nearest' : 'linear';
      const address = {repeat: 'repeat', clamp: 'clamp-to-edge', mirror: 'mirror-repeat'}[d.address];
      entries1.push({binding: t.texture, resource: tex.createView()});
      entries1.push({binding: t.sampler, resource: device.createSampler({magFilter: filter, minFilter: filter, mipmapFilter: filter, addressModeU: address, addressModeV: address})});
    }
    const color = device.createTexture({size: [m.width, m.height], format: 'rgba16float', usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING});
    const depth = tmp(device.createTexture({size: [m.width, m.height], format: 'depth32float', usage: GPUTextureUsage.RENDER_ATTACHMENT}));
    const [r, g, b] = m.background;
    const pass = enc.beginRenderPass({
      colorAttachments: [{view: color.createView(), clearValue: {r, g, b, a: 1}, loadOp: 'clear', storeOp: 'store'}],
      depthStencilAttachment: {view: depth.createView(), depthClearValue: 1, depthLoadOp: 'clear', depthStoreOp: 'store'},
    });
    pass.setPipeline(pipe);
    // The runtime's layouts: every binding the manifest declares.
    const bgl = layouts.groups(manifest, v);
    const group = (i, entries) => pass.setBindGroup(i, device.createBindGroup({layout: bgl[i], entries}));
    group(0, entries0);
    group(1, entries1);
    m.objects.forEach((o, oi) => {
      const object = new ArrayBuffer(144);
      new Float32Array(object, 0, 16).set(o.model);
      new Float32Array(object, 64, 16).set(o.normal);
      new Uint32Array(object, 128, 4).set([0, oi, 0, 0]);
      group(2, [{binding: 0, resource: {buffer: tmp(buf(object, U.UNIFORM))}}]);
      const mesh = meshes[o.mesh];
      pass.setVertexBuffer(0, mesh.s0);
      pass.setVertexBuffer(1, tmp(buf(new Float32Array([...o.model, ...o.normal]), U.VERTEX)));
      pass.setVertexBuffer(2, mesh.s2);
      pass.setIndexBuffer(mesh.index, 'uint32');
      pass.drawIndexed(mesh.count);
    });
    pass.end();
    device.queue.submit([enc.finish()]);
    // Destroyed once the submitted work that uses them is done.
    for (const r of made) r.destroy();
    return {color, variant: v};
  };
  // The encoded frame into `view` (a canvas's or an offscreen texture's).
  const present = (color, view, format) => {
    const p = encoder(format);
    const enc = device.createCommandEncoder();
    const pass = enc.beginRenderPass({colorAttachments: [{view, loadOp: 'clear', clearValue: {r: 0, g: 0, b: 0, a: 1}, storeOp: 'store'}]});
    pass.setPipeline(p);
    pass.setBindGroup(0, device.createBindGroup({layout: p.getBindGroupLayout(0), entries: [{binding: 0, resource: color.createView()}]}));
    pass.draw(3);
    pass.end();
    device.queue.submit([enc.finish()]);
  };
  // The frame's 8-bit codes, read back; the frame is freed.
  const codes = async (color, w, h) => {
    const t = device.createTexture({size: [w, h], format: 'rgba8unorm', usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC});
    present(color, t.createView(), 'rgba8unorm');
    const row = Math.ceil(w * 4 / 256) * 256;
    const out = device.createBuffer({size: row * h, usage: U.COPY_DST | U.MAP_READ});
    const enc = device.createCommandEncoder();
    enc.copyTextureToBuffer({texture: t}, {buffer: out, bytesPerRow: row}, [w, h]);
    device.queue.submit([enc.finish()]);
    await out.mapAsync(GPUMapMode.READ);
    const data = new Uint8Array(out.getMappedRange());
    const px = new Uint8Array(w * h * 4);
    for (let y = 0; y < h; y++) px.set(data.subarray(y * row, y * row + w * 4), y * w * 4);
    out.unmap();
    out.destroy(); t.destroy(); color.destroy();
    return px;
  };
  const expected = async (path, w, h) => {
    const img = await createImageBitmap(await (await fetch(path)).blob());
    const c = new OffscreenCanvas(w, h);
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    return g.getImageData(0, 0, w, h).data;
  };
  // Pixels within 2 codes per channel, of all.
  const compare = (a, b) => {
    let within = 0;
    for (let i = 0; i < a.length; i += 4) {
      if (Math.abs(a[i] - b[i]) <= 2 && Math.abs(a[i + 1] - b[i + 1]) <= 2 && Math.abs(a[i + 2] - b[i + 2]) <= 2) within++;
    }
    return within;
  };
  const defaults = (m) => Object.fromEntries(m.params.map((p) => [p.name, p.default]));
  const drive = new URLSearchParams(location.search).has('drive');
  for (const m of live.materials) {
    const section = document.getElementById(m.name);
    // Every case against glaze's render of it.
    for (const c of m.cases) {
      const r = await draw(m, defaults(m), c.features, c.lights);
      if (r.why) { say('case ' + m.name + ' ' + c.label + ' skipped ' + r.why); continue; }
      const got = await codes(r.color, m.width, m.height);
      const want = await expected(c.expected, m.width, m.height);
      say('case ' + m.name + ' ' + c.label + ' pixels ' + (m.width * m.height) + ' within2 ' + compare(got, want) + ' variant ' + r.variant.hash);
    }
    if (!section) continue;
    // The interactive view: the default case, redrawn on every change.
    const base = m.cases[0];
    const state = {params: defaults(m), features: {...base.features}, counts: poolCounts(base.lights), yaw: 0, pitch: 0};
    const lights = () => poolLights(m, state.counts);
    const camera = () => orbit(m, state.yaw, state.pitch);
    const canvas = document.createElement('canvas');
    canvas.width = m.width; canvas.height = m.height;
    canvas.className = 'live';
    const ctx = canvas.getContext('webgpu');
    const format = navigator.gpu.getPreferredCanvasFormat();
    ctx.configure({device, format});
    const status = document.createElement('span');
    const panel = document.createElement('div');
    panel.className = 'live-panel';
    panel.append(canvas, status);
    section.querySelector('h2').after(panel);
    const redraw = async () => {
      const r = await draw(m, state.params, state.features, lights(), camera());
      if (r.why) { status.textContent = ' ' + r.why; return null; }
      present(r.color, ctx.getCurrentTexture().createView(), format);
      r.color.destroy();
      status.textContent = ' live: ' + r.variant.wgsl;
      return r;
    };
    const controls = document.createElement('div');
    for (const p of m.params) {
      const label = document.createElement('label');
      label.textContent = ' ' + p.name + ' ';
      const input = document.createElement('input');
      if (p.components === 1) {
        input.type = 'range';
        input.min = p.min ?? 0; input.max = p.max ?? Math.max(1, 4 * Math.abs(p.default[0]));
        input.step = 'any'; input.value = p.default[0];
        input.oninput = () => { state.params[p.name] = [Number(input.value)]; redraw(); };
      } else if (p.components === 3) {
        // The picker shows sRGB codes (a value above 1 shows as 1); the
        // parameter is linear.
        const enc = (v) => { const x = Math.min(1, Math.max(0, v)); return Math.round(255 * (x <= 0.0031308 ? 12.92 * x : 1.055 * Math.pow(x, 1 / 2.4) - 0.055)); };
        const dec = (c) => { const x = c / 255; return x <= 0.04045 ? x / 12.92 : Math.pow((x + 0.055) / 1.055, 2.4); };
        input.type = 'color';
        input.value = '#' + p.default.map((x) => enc(x).toString(16).padStart(2, '0')).join('');
        input.oninput = () => {
          const h = input.value;
          state.params[p.name] = [1, 3, 5].map((i) => dec(parseInt(h.slice(i, i + 2), 16)));
          redraw();
        };
      } else continue;
      input.dataset.param = p.name;
      label.append(input);
      controls.append(label);
    }
    for (const f of m.features) {
      if (f.allowed.length < 2) continue;
      const label = document.createElement('label');
      label.textContent = ' ' + f.name + ' ';
      const input = document.createElement(f.is_bool ? 'input' : 'select');
      if (f.is_bool) { input.type = 'checkbox'; input.checked = state.features[f.name] === 'true'; }
      else for (const v of f.allowed) input.add(new Option(v, v, false, v === state.features[f.name]));
      input.onchange = () => { state.features[f.name] = f.is_bool ? String(input.checked) : input.value; redraw(); };
      label.append(input);
      controls.append(label);
    }
    // Lights per configuration: 0 up to as many as the pool has; counts
    // the build lacks say so in the status line.
    const takes = new Set(manifest.variants.filter((v) => v.material === m.name).flatMap((v) => Object.keys(v.light_configs)));
    const pooled = poolCounts(m.pool.filter((l) => takes.has(l.config)));
    for (const [config, most] of Object.entries(pooled)) {
      const label = document.createElement('label');
      label.textContent = ' ' + config + ' lights ';
      const input = document.createElement('select');
      for (let n = 0; n <= most; n++) input.add(new Option(String(n), String(n), false, n === (state.counts[config] || 0)));
      input.dataset.lights = config;
      input.onchange = () => { state.counts[config] = Number(input.value); redraw(); };
      label.append(input);
      controls.append(label);
    }
    // The orbit: drag on the canvas (yaw about the camera's up, pitch
    // towards it); double-click returns to the scene's camera.
    let dragging = null;
    canvas.onpointerdown = (e) => { dragging = [e.clientX, e.clientY, state.yaw, state.pitch]; canvas.setPointerCapture(e.pointerId); };
    canvas.onpointermove = (e) => {
      if (!dragging) return;
      state.yaw = dragging[2] - (e.clientX - dragging[0]) * 0.5;
      state.pitch = dragging[3] + (e.clientY - dragging[1]) * 0.5;
      redraw();
    };
    canvas.onpointerup = () => { dragging = null; };
    canvas.ondblclick = () => { state.yaw = 0; state.pitch = 0; redraw(); };
    canvas.title = 'drag to orbit; double-click to reset';
    panel.append(controls);
    await redraw();
    // For tests: set each parameter in turn as its control could — a
    // slider to the far end of its range, a colour to its opposite — and
    // count the pixels that change; the first that changes any is said.
    if (drive) {
      const before = await draw(m, state.params, state.features, lights(), camera());
      if (before.why) continue;
      const a = await codes(before.color, m.width, m.height);
      const changes = (b) => { let n = 0; for (let i = 0; i < a.length; i += 4) if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) n++; return n; };
      // The page's camera at rest is the scene's (glam's matrix, to f32).
      const at = camera().view_proj;
      say('camera ' + m.name + ' diff ' + Math.max(...at.map((x, i) => Math.abs(x - m.view_proj[i]))).toExponential(2));
      const turned = await draw(m, state.params, state.features, lights(), orbit(m, 40, 15));
      say('orbit ' + m.name + ' changed ' + changes(await codes(turned.color, m.width, m.height)));
      // One more light of each pooled configuration than the build has:
      // the page says it is not built, never draws something else.
      for (const [config, most] of Object.entries(pooled)) {
        const more = {...state.counts, [config]: most};
        const r = await draw(m, state.params, state.features, poolLights(m, more), camera());
        say('lights ' + m.name + ' ' + config + '=' + most + ' ' + (r.why ? 'not-built ' + r.why : 'changed ' + changes(await codes(r.color, m.width, m.height))));
      }
      let said = false;
      for (const p of m.params) {
        const input = controls.querySelector(`input[data-param="${p.name}"]`);
        if (!input) continue;
        let to;
        if (input.type === 'range') {
          const lo = Number(input.min), hi = Number(input.max);
          to = [Math.abs(p.default[0] - lo) > Math.abs(p.default[0] - hi) ? lo : hi];
        } else {
          to = p.default.map((x) => (x > 0.5 ? 0 : 1));
        }
        const after = await draw(m, {...state.params, [p.name]: to}, state.features, lights(), camera());
        if (after.why) continue;
        const changed = changes(await codes(after.color, m.width, m.height));
        if (changed > 0) { say('drive ' + m.name + ' ' + p.name + ' ' + JSON.stringify(p.default) + '->' + JSON.stringify(to) + ' changed ' + changed); said = true; break; }
      }
      if (!said) say('drive ' + m.name + ' none changed');
    }
  }
  await device.queue.onSubmittedWorkDone();
  say('errors ' + errors.length + (errors.length ? ' ' + errors.slice(0, 5).join(' | ') : ''));
  say('done');
})().catch((e) => { console.log('GLAZE failed ' + e + ' ' + (e.stack || '')); console.log('GLAZE done'); });
