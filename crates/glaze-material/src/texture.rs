//! Texture parameters (`type = "texture2d"`): an image a template samples,
//! with its colour space and sampler. The names of every field are fixed
//! (docs/textures.md); a scene overrides them with the same names, so the
//! parsing of each field's value lives here once.

use glaze_diag::{FileId, Loc};

/// How a texture's texels are decoded on sampling.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ColorSpace {
    /// Colour: an `*Srgb` format, decoded to linear by the sampler.
    Srgb,
    /// Data (normals, roughness): read as stored.
    Linear,
}

impl ColorSpace {
    pub const NAMES: [&'static str; 2] = ["srgb", "linear"];

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "srgb" => Self::Srgb,
            "linear" => Self::Linear,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Srgb => "srgb",
            Self::Linear => "linear",
        }
    }
}

/// The texture filter: magnification, minification and mip selection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Filter {
    /// The nearest texel of level 0's nearest mip.
    Nearest,
    /// Four texels of the nearest mip.
    Bilinear,
    /// Bilinear in the two nearest mips, blended.
    Trilinear,
    /// Trilinear along the footprint's long axis (`anisotropy` taps).
    Anisotropic,
}

impl Filter {
    pub const NAMES: [&'static str; 4] = ["nearest", "bilinear", "trilinear", "anisotropic"];

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "nearest" => Self::Nearest,
            "bilinear" => Self::Bilinear,
            "trilinear" => Self::Trilinear,
            "anisotropic" => Self::Anisotropic,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Whether the filter reads mip levels beyond the first.
    pub fn uses_mips(self) -> bool {
        matches!(self, Self::Trilinear | Self::Anisotropic)
    }
}

/// What a coordinate outside [0, 1] reads (both axes alike).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Address {
    /// WebGPU's `repeat`.
    Repeat,
    /// WebGPU's `clamp-to-edge`.
    Clamp,
    /// WebGPU's `mirror-repeat`.
    Mirror,
}

impl Address {
    pub const NAMES: [&'static str; 3] = ["repeat", "clamp", "mirror"];

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "repeat" => Self::Repeat,
            "clamp" => Self::Clamp,
            "mirror" => Self::Mirror,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// A sampler's settings. None of them changes a variant's code: they are
/// not in its key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Sampling {
    pub filter: Filter,
    /// 1..=16; above 1 only with `Filter::Anisotropic`.
    pub anisotropy: u8,
    pub address: Address,
}

impl Default for Sampling {
    fn default() -> Self {
        Self {
            filter: Filter::Trilinear,
            anisotropy: 1,
            address: Address::Repeat,
        }
    }
}

/// The most anisotropy WebGPU lets a sampler ask for.
pub const MAX_ANISOTROPY: u8 = 16;

/// Where a texture's texels come from.
#[derive(Clone, Debug, PartialEq)]
pub enum TextureSource {
    /// One linear RGBA colour: a 1×1 texture (stored 8-bit in the
    /// texture's colour space, as a 1×1 image file would be).
    Constant([f64; 4]),
    /// An image file, `path` relative to the file `from` that names it.
    File { path: String, from: FileId },
    /// Image `image` inside the glTF file `file` (a buffer view or a data
    /// URI): only a scene's imported glTF material has one.
    Embedded { file: FileId, image: usize },
}

/// A `texture2d` parameter.
#[derive(Clone, Debug)]
pub struct TextureParam {
    pub name: String,
    pub default: TextureSource,
    pub color_space: ColorSpace,
    pub sampling: Sampling,
    /// `feature = "NAME"`: the boolean feature whose nodes read this
    /// texture; a scene that sets the texture turns it on (unless it sets
    /// the feature itself). Checked to be a boolean axis by glaze-graph.
    pub feature: Option<crate::Named>,
    pub doc: String,
    pub loc: Loc,
}

/// The type name of a texture parameter.
pub const TEXTURE2D: &str = "texture2d";

/// The 8-bit code a linear value is stored as in `space` (round to
/// nearest): what a 1×1 texture of a constant holds.
pub fn code_of(linear: f64, space: ColorSpace, alpha: bool) -> u8 {
    let x = linear.clamp(0.0, 1.0);
    let e = match space {
        ColorSpace::Srgb if !alpha => crate::srgb::encode(x),
        _ => x,
    };
    (e * 255.0).round() as u8
}

/// The checked value of `anisotropy`: 1..=16.
pub fn anisotropy(value: i64) -> Result<u8, String> {
    if (1..=i64::from(MAX_ANISOTROPY)).contains(&value) {
        Ok(value as u8)
    } else {
        Err(format!(
            "`anisotropy` = {value} is outside 1..={MAX_ANISOTROPY} (the taps along a footprint's long axis)"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_are_stored_as_the_codes_an_image_would_hold() {
        assert_eq!(code_of(1.0, ColorSpace::Srgb, false), 255);
        assert_eq!(code_of(0.0, ColorSpace::Srgb, false), 0);
        // 0.5 linear is sRGB code 188 (0.7354 encoded).
        assert_eq!(code_of(0.5, ColorSpace::Srgb, false), 188);
        assert_eq!(code_of(0.5, ColorSpace::Linear, false), 128);
        // Alpha is coverage: never encoded.
        assert_eq!(code_of(0.5, ColorSpace::Srgb, true), 128);
        assert_eq!(code_of(7.0, ColorSpace::Linear, false), 255);
    }

    #[test]
    fn anisotropy_is_one_to_sixteen() {
        assert_eq!(anisotropy(16), Ok(16));
        assert!(anisotropy(0).is_err());
        assert!(anisotropy(17).is_err());
    }
}
