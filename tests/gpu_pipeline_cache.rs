//! The disk pipeline cache: saved, used again, and ignored with a note —
//! never a crash, never another image — when it is truncated, random,
//! corrupted or missing; the GL backend, which offers none, says so.

mod gpu_support;

use glaze_render::Renderer;
use glaze_runtime::{Backend, Gpu};
use gpu_support::*;

fn render_with(dir: &std::path::Path, backend: Backend) -> (Vec<String>, Vec<[f32; 3]>, Gpu) {
    let mut p = project();
    let s = scene(&mut p, "gpu/gooch-plane.toml");
    let mut gpu = Gpu::new(Some(backend)).unwrap();
    let notes = gpu.use_pipeline_cache(dir);
    let mut r = Renderer::new(gpu, p.clone());
    let (img, _) = r.render(&s).unwrap();
    (notes, img.pixels, r.into_gpu())
}

#[test]
fn a_pipeline_cache_is_saved_reused_and_ignored_when_broken() {
    let dir = std::env::temp_dir().join(format!("glaze-pc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (notes, first, gpu) = render_with(&dir, Backend::Vulkan);
    assert!(notes.is_empty(), "{notes:?}");
    let file = gpu
        .save_pipeline_cache()
        .unwrap()
        .expect("lavapipe offers a cache");
    let good = std::fs::read(&file).unwrap();
    assert!(good.len() > 40, "{} bytes", good.len());
    // Used again: no note, the same image.
    let (notes, again, _) = render_with(&dir, Backend::Vulkan);
    assert!(notes.is_empty(), "{notes:?}");
    assert_eq!(again, first);
    // Broken files: a note naming the file and why, then the same image.
    let mut flipped = good.clone();
    *flipped.last_mut().unwrap() ^= 0x5a;
    let random: Vec<u8> = (0..4096u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    for (bytes, why) in [
        (good[..good.len() / 2].to_vec(), "truncated"),
        (good[..10].to_vec(), "truncated"),
        (random, "not a glaze pipeline cache"),
        (flipped, "corrupted"),
        (Vec::new(), "not a glaze pipeline cache"),
    ] {
        std::fs::write(&file, &bytes).unwrap();
        let (notes, img, _) = render_with(&dir, Backend::Vulkan);
        assert_eq!(notes.len(), 1, "{notes:?}");
        assert!(
            notes[0].contains(why) && notes[0].contains("ignored"),
            "{why}: {notes:?}"
        );
        assert_eq!(img, first, "{why}");
    }
    // What would hang or never end is ignored unread, with a note: a FIFO,
    // a link to /dev/zero, a file past the bound.
    #[cfg(unix)]
    for (make, why) in [
        (
            (|f: &std::path::Path| {
                assert!(
                    std::process::Command::new("mkfifo")
                        .arg(f)
                        .status()
                        .unwrap()
                        .success()
                )
            }) as fn(&std::path::Path),
            "not a regular file",
        ),
        (
            |f: &std::path::Path| std::os::unix::fs::symlink("/dev/zero", f).unwrap(),
            "not a regular file",
        ),
        (
            |f: &std::path::Path| {
                let h = std::fs::File::create(f).unwrap();
                h.set_len(glaze_runtime::MAX_PIPELINE_CACHE_BYTES + 1)
                    .unwrap();
            },
            "glaze reads pipeline caches of at most",
        ),
    ] {
        std::fs::remove_file(&file).unwrap();
        make(&file);
        let (notes, img, _) = render_with(&dir, Backend::Vulkan);
        assert_eq!(notes.len(), 1, "{notes:?}");
        assert!(notes[0].contains(why), "{why}: {notes:?}");
        assert_eq!(img, first, "{why}");
    }
    // GL offers none, and says so.
    let (notes, _, gpu) = render_with(&dir, Backend::Gl);
    assert!(notes[0].contains("offers no pipeline cache"), "{notes:?}");
    assert_eq!(gpu.save_pipeline_cache().unwrap(), None);
    std::fs::remove_dir_all(&dir).unwrap();
}
