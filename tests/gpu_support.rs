//! Shared by the GPU tests: the shipped project, scenes, and the pixel by
//! pixel comparison with the f64 reference on a backend.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glaze_compile::{LoadOptions, Project};
use glaze_diag::ToDiagnostic;
use glaze_reference::ReferenceImage;
use glaze_render::{LinearImage, Renderer};
use glaze_runtime::{Backend, Gpu};
use glaze_scene::{Scene, SceneContext, parse_scene};

/// f32 against f64, per channel: |gpu − ref| ≤ ABS + REL·|ref|. The
/// float paths differ in rounding only (matrices, normalisation,
/// interpolation, `pow`); Gooch's highlight factor 100·(r·v) − 97 scales
/// those by 100 inside its transition band, which ABS covers.
pub const REL: f64 = 1e-4;
pub const ABS: f64 = 2e-5;

/// How far a GPU channel may lie from the f64 reference: |gpu − ref| ≤
/// abs + rel·|ref|. The one definition every GPU test compares with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    pub abs: f64,
    pub rel: f64,
}

impl Tolerance {
    /// f32 against f64 (`ABS`, `REL`).
    pub const F32: Self = Self { abs: ABS, rel: REL };
    /// Half floats hold 11 significant bits: where a frame blends,
    /// accumulates or resolves its MSAA samples in them (GL's blend target
    /// and hardware resolve, rgba16float accumulation), four half ulps
    /// (2⁻¹¹ relative each) for the samples' rounding and the pass after;
    /// the absolute part is what layers blended in half floats need (the
    /// MSAA resolve alone stays within 1e-4).
    pub const HALF: Self = Self {
        abs: 2e-4,
        rel: 2e-3,
    };

    /// A frame's tolerance: half floats where any of its targets holds
    /// them (the report lists every texture the frame allocated).
    pub fn of(report: &glaze_render::FrameReport) -> Self {
        let half = report
            .targets
            .iter()
            .any(|t| t.format == Some(wgpu::TextureFormat::Rgba16Float))
            || report.passes.iter().any(|p| p.contains("Rgba16Float"));
        if half { Self::HALF } else { Self::F32 }
    }

    /// The same with another absolute part (the caller says why).
    pub fn with_abs(self, abs: f64) -> Self {
        Self { abs, ..self }
    }

    /// The error allowed against `want`.
    pub fn allowed(&self, want: f64) -> f64 {
        self.abs + self.rel * want.abs()
    }

    pub fn allows(&self, got: f64, want: f64) -> bool {
        (got - want).abs() <= self.allowed(want)
    }
}

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn project() -> Project {
    let r = root();
    Project::load(&LoadOptions::new(r.join("materials"), r.join("templates")))
        .unwrap_or_else(|e| panic!("{}", e.render()))
}

pub fn scene(project: &mut Project, name: &str) -> Scene {
    let path = root().join("tests/scenes").join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut s = scene_text(project, &path.to_string_lossy(), text);
    // Its meshes and images, read as `glaze_compile::load_scene` reads them.
    glaze_compile::meshes::load_scene_meshes(&mut project.sources, &project.materials, &mut s)
        .unwrap_or_else(|d| panic!("{}", project.sources.render(&d)));
    glaze_compile::textures::load_scene_textures(&project.sources, &mut s)
        .unwrap_or_else(|d| panic!("{}", project.sources.render(&d)));
    s
}

/// A scene from its text, shown as `name` in diagnostics.
pub fn scene_text(project: &mut Project, name: &str, text: String) -> Scene {
    let file = project.sources.add(name, text);
    let cx = SceneContext {
        materials: &project.materials,
        library: &project.library,
    };
    parse_scene(file, project.sources.text(file), &cx).unwrap_or_else(|e| {
        let d: Vec<_> = e.iter().map(ToDiagnostic::to_diagnostic).collect();
        panic!("{}", project.sources.render(&d))
    })
}

pub struct Comparison {
    pub compared: usize,
    pub worst: f64,
    pub worst_at: (u32, u32),
}

pub fn compare(project: &Project, scene: &Scene, backend: Backend) -> Comparison {
    compare_except(project, scene, backend, &|_, _| false)
}

pub fn compare_except(
    project: &Project,
    scene: &Scene,
    backend: Backend,
    skip: &dyn Fn(u32, u32) -> bool,
) -> Comparison {
    compare_with(project, scene, backend, skip, ABS)
}

/// As `compare_except`, with the absolute tolerance `abs` (per channel).
pub fn compare_with(
    project: &Project,
    scene: &Scene,
    backend: Backend,
    skip: &dyn Fn(u32, u32) -> bool,
    abs: f64,
) -> Comparison {
    let gpu = Gpu::new(Some(backend)).unwrap_or_else(|e| panic!("{backend}: {e}"));
    let mut renderer = Renderer::new(gpu, project.clone());
    let (img, _) = renderer
        .render(scene)
        .unwrap_or_else(|e| panic!("{backend}: {e}"));
    let reference = glaze_reference::render(scene, &project.materials).unwrap();
    compare_images(
        &img,
        &reference,
        &backend.to_string(),
        skip,
        Tolerance::F32.with_abs(abs),
    )
}

/// Every pixel finite, and every comparable pixel within `tol` per
/// channel.
pub fn compare_images(
    img: &LinearImage,
    reference: &ReferenceImage,
    what: &str,
    skip: &dyn Fn(u32, u32) -> bool,
    tol: Tolerance,
) -> Comparison {
    let mut c = Comparison {
        compared: 0,
        worst: 0.0,
        worst_at: (0, 0),
    };
    for y in 0..img.height {
        for x in 0..img.width {
            let i = (y * img.width + x) as usize;
            let got = img.pixels[i];
            assert!(
                got.iter().all(|v| v.is_finite()),
                "{what}: non-finite pixel at ({x}, {y})"
            );
            if !reference.comparable[i] || skip(x, y) {
                continue;
            }
            let want = reference.pixels[i].to_array();
            for ch in 0..3 {
                let err = (got[ch] as f64 - want[ch]).abs();
                let allowed = tol.allowed(want[ch]);
                assert!(
                    err <= allowed,
                    "{what}: pixel ({x}, {y}) channel {ch}: gpu {} vs reference {} (error {err:.3e} > {allowed:.3e})",
                    got[ch],
                    want[ch]
                );
                if err / allowed > c.worst {
                    c.worst = err / allowed;
                    c.worst_at = (x, y);
                }
            }
            c.compared += 1;
        }
    }
    c
}

pub fn check_scene(name: &str, min_lit_pixels: usize) {
    check_scene_abs(name, min_lit_pixels, ABS)
}

/// As `check_scene`, with a wider absolute tolerance (per channel).
pub fn check_scene_abs(name: &str, min_lit_pixels: usize, abs: f64) {
    let mut p = project();
    let s = scene(&mut p, name);
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    let lit = reference.object.iter().filter(|o| o.is_some()).count();
    assert!(
        lit >= min_lit_pixels,
        "{name}: only {lit} pixels show an object"
    );
    for backend in [Backend::Vulkan, Backend::Gl] {
        let c = compare_with(&p, &s, backend, &|_, _| false, abs);
        assert!(
            c.compared > lit / 2,
            "{name} {backend}: compared only {} pixels",
            c.compared
        );
        eprintln!(
            "{name} {backend}: {} pixels within tolerance, worst at {:?} used {:.0}% of it",
            c.compared,
            c.worst_at,
            c.worst * 100.0
        );
    }
}

/// Hard cases (docs/numerics.md): every pixel finite on both backends,
/// and within tolerance of the reference except where `skip` says the
/// value is too sensitive to f32 rounding of the position to compare.
pub fn check_hard(name: &str) {
    check_hard_except(name, &|_, _| false)
}

pub fn check_hard_except(name: &str, skip: &dyn Fn(u32, u32) -> bool) {
    let mut p = project();
    let s = scene(&mut p, name);
    let reference = glaze_reference::render(&s, &p.materials).unwrap();
    assert!(
        reference.pixels.iter().all(|c| c.is_finite()),
        "{name}: reference not finite"
    );
    for backend in [Backend::Vulkan, Backend::Gl] {
        let c = compare_except(&p, &s, backend, skip);
        eprintln!(
            "{name} {backend}: {} pixels, worst used {:.0}% of the tolerance",
            c.compared,
            c.worst * 100.0
        );
    }
}

/// Every channel of two renders of one scene within the f32 tolerance of
/// each other (`what` names them in a failure); the pixels compared.
pub fn assert_same_pixels(a: &[[f32; 3]], b: &[[f32; 3]], what: &str) -> usize {
    assert_eq!(a.len(), b.len(), "{what}: sizes");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        for ch in 0..3 {
            assert!(
                Tolerance::F32.allows(x[ch] as f64, y[ch] as f64),
                "{what}: pixel {i} channel {ch}: {} vs {}",
                x[ch],
                y[ch]
            );
        }
    }
    a.len()
}
