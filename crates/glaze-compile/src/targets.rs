//! Cross-compilation: a validated variant written by naga's backends for
//! engines that do not load WGSL (`glaze build --target spirv,glsl,...`).

use naga::back;

/// A shading language a build can write besides WGSL.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Target {
    /// SPIR-V 1.0 binary (`.spv`).
    Spirv,
    /// GLSL 4.50 core, one file per entry point (`.vert.glsl`,
    /// `.frag.glsl`, `.comp.glsl`).
    Glsl,
    /// Metal Shading Language (`.metal`).
    Msl,
    /// HLSL shader model 5.1 (`.hlsl`).
    Hlsl,
}

impl Target {
    pub const NAMES: [&'static str; 4] = ["spirv", "glsl", "msl", "hlsl"];
    pub const ALL: [Self; 4] = [Self::Spirv, Self::Glsl, Self::Msl, Self::Hlsl];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The suffixes of the files this target writes (what a cache entry
    /// or a manifest may name for it, nothing else).
    pub fn suffixes(self) -> &'static [&'static str] {
        match self {
            Self::Spirv => &[".spv"],
            Self::Glsl => &[".vert.glsl", ".frag.glsl", ".comp.glsl"],
            Self::Msl => &[".metal"],
            Self::Hlsl => &[".hlsl"],
        }
    }

    /// `wgsl,spirv,glsl`: the targets besides WGSL (always written), in
    /// order, each once.
    pub fn parse_list(list: &str) -> Result<Vec<Self>, String> {
        let mut out = Vec::new();
        for t in list.split(',').map(str::trim).filter(|t| !t.is_empty()) {
            if t == "wgsl" {
                continue;
            }
            match Self::NAMES.iter().position(|n| *n == t) {
                Some(i) => out.push(Self::ALL[i]),
                None => {
                    return Err(format!(
                        "unknown target `{t}`{}: the targets are wgsl, {}",
                        glaze_diag::did_you_mean(t, Self::NAMES.iter().copied())
                            .map_or(String::new(), |s| format!(" (did you mean `{s}`?)")),
                        Self::NAMES.join(", ")
                    ));
                }
            }
        }
        out.sort();
        out.dedup();
        Ok(out)
    }
}

/// A shader's files for one target: (file suffix, bytes).
pub type TargetFiles = Vec<(String, Vec<u8>)>;

fn stage_suffix(stage: naga::ShaderStage) -> &'static str {
    match stage {
        naga::ShaderStage::Vertex => "vert",
        naga::ShaderStage::Fragment => "frag",
        _ => "comp",
    }
}

/// Writes a validated module in `target`'s language.
pub fn translate(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    target: Target,
) -> Result<TargetFiles, String> {
    match target {
        Target::Spirv => {
            let words = back::spv::write_vec(module, info, &back::spv::Options::default(), None)
                .map_err(|e| e.to_string())?;
            Ok(vec![(".spv".into(), bytemuck_words(&words))])
        }
        Target::Glsl => {
            let options = back::glsl::Options {
                version: back::glsl::Version::Desktop(450),
                ..Default::default()
            };
            let mut files = Vec::new();
            for ep in &module.entry_points {
                let mut text = String::new();
                let pipeline = back::glsl::PipelineOptions {
                    shader_stage: ep.stage,
                    entry_point: ep.name.clone(),
                    multiview: None,
                };
                let mut w = back::glsl::Writer::new(
                    &mut text,
                    module,
                    info,
                    &options,
                    &pipeline,
                    naga::proc::BoundsCheckPolicies::default(),
                )
                .map_err(|e| e.to_string())?;
                w.write().map_err(|e| e.to_string())?;
                files.push((
                    format!(".{}.glsl", stage_suffix(ep.stage)),
                    text.into_bytes(),
                ));
            }
            Ok(files)
        }
        Target::Msl => {
            let (text, _) = back::msl::write_string(
                module,
                info,
                &back::msl::Options::default(),
                &back::msl::PipelineOptions::default(),
            )
            .map_err(|e| e.to_string())?;
            Ok(vec![(".metal".into(), text.into_bytes())])
        }
        Target::Hlsl => {
            let mut text = String::new();
            let options = back::hlsl::Options::default();
            let pipeline = back::hlsl::PipelineOptions::default();
            let mut w = back::hlsl::Writer::new(&mut text, &options, &pipeline);
            w.write(module, info, None).map_err(|e| e.to_string())?;
            Ok(vec![(".hlsl".into(), text.into_bytes())])
        }
    }
}

/// SPIR-V words as little-endian bytes.
fn bytemuck_words(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}
