// glaze's pipeline layouts in WebGPU, as glaze-runtime makes them
// (crates/glaze-runtime/src/materials/layouts.rs), from a build's manifest
// alone (docs/ARCHITECTURE.md, "The generated shader's interface"): group
// 0 the frame (112 bytes), each light binding (uniform, or read-only
// storage for dynamic counts; its least size from the light struct's
// stride) and the shadow buffers; group 1 MaterialParams, Hoisted and each
// texture and sampler; group 2 the object (144 bytes); group 3 a
// transparency form's. Shared by webgpu.html and live.js.
function glazeLayouts(device) {
  const VF = GPUShaderStage.VERTEX | GPUShaderStage.FRAGMENT;
  const FRAME = 112, OBJECT = 144, SHADOW_ENTRY = 176, SHADOWED = 48;
  const buffer = (binding, type, min, visibility = VF) => ({binding, visibility, buffer: {type, minBindingSize: min}});
  const layouts = new Map();
  const layoutOf = (desc) => {
    const key = JSON.stringify(desc);
    if (!layouts.has(key)) layouts.set(key, device.createBindGroupLayout({entries: desc}));
    return layouts.get(key);
  };
  // The bind group layouts of variant `v` of `manifest`, by group.
  const groups = (manifest, v) => {
    const stride = (kind) => manifest.light_layouts.find((l) => l.kind === kind).stride;
    const frame = [buffer(0, 'uniform', FRAME)];
    for (const b of v.light_bindings) {
      frame.push(b.dynamic
        ? buffer(b.binding, 'read-only-storage', b.lights_offset + stride(b.kind))
        : buffer(b.binding, 'uniform', b.len * stride(b.kind)));
    }
    if (v.shadows) frame.push(buffer(14, 'read-only-storage', SHADOW_ENTRY * SHADOWED), buffer(15, 'read-only-storage', 4));
    const material = [];
    // An ubershader's parameters end in its feature values: its own size.
    const params = v.params_size ?? manifest.materials.find((m) => m.name === v.material).params_size;
    if (params > 0) material.push(buffer(0, 'uniform', params));
    if (v.hoist) material.push(buffer(1, 'uniform', v.hoist.size));
    for (const t of (v.textures || [])) {
      material.push({binding: t.texture, visibility: VF, texture: {sampleType: 'float'}});
      material.push({binding: t.sampler, visibility: VF, sampler: {type: 'filtering'}});
    }
    const pass = {peel: 'peel', list: 'list'}[v.output];
    const seed = ['stochastic', 'list', 'cutout'].includes(v.output);
    const object = [buffer(0, 'uniform', OBJECT, pass || seed ? VF : GPUShaderStage.VERTEX)];
    const out = [layoutOf(frame), layoutOf(material), layoutOf(object)];
    const depth = (binding) => ({binding, visibility: GPUShaderStage.FRAGMENT, texture: {sampleType: 'unfilterable-float'}});
    const storage = (binding) => ({binding, visibility: GPUShaderStage.FRAGMENT, buffer: {type: 'storage'}});
    if (pass === 'peel') out.push(layoutOf([depth(0), depth(1)]));
    if (pass === 'list') out.push(layoutOf([storage(0), storage(1), depth(2)]));
    return out;
  };
  return {
    groups,
    pipelineLayout: (manifest, v) => device.createPipelineLayout({bindGroupLayouts: groups(manifest, v)}),
    count: () => layouts.size,
  };
}
