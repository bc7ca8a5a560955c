//! `[output.transparency]`: how a scene's blended objects are resolved,
//! read with a span per field; and the checks that need the whole scene
//! (a method that needs MSAA, or cannot draw additive objects).

use glaze_diag::{Loc, suggestion};
use toml::{Spanned, Value};

use crate::antialias::AaTable;
use crate::ctx::Ctx;
use crate::{AaMethod, AlphaMode, Antialias, Blend, Object, Output, Scene, SceneError};

/// A scene's transparency method (docs/transparency.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Transparency {
    pub method: TransparencyMethod,
    /// Where the scene chose it (its `method` field, else `[output]`).
    pub loc: Loc,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransparencyMethod {
    /// Back to front by the distance of the objects' centres, `over`.
    Sorted,
    /// In file order, `over`: the error sorting avoids.
    Unsorted,
    /// Front to back (the reverse of `sorted`) with the under operator
    /// into a layer, composited over the opaque image.
    Under,
    /// A fragment survives where α exceeds the pixel's 4×4 Bayer threshold.
    ScreenDoor,
    /// MSAA coverage from α (the scene must use MSAA).
    AlphaToCoverage,
    /// `samples` frames of random coverage (Enderton et al. 2010), averaged.
    Stochastic { samples: u32, seed: u64 },
    /// `layers` depth peels (Everitt 2001), composited front to back.
    DepthPeeling { layers: u32 },
    /// Weighted blended order-independent transparency.
    Weighted {
        weight: WeightFn,
        format: AccumFormat,
    },
    /// Fragments appended to per-pixel lists, sorted in a resolve pass;
    /// exact up to `max_fragments` a pixel.
    PerPixelList { max_fragments: u32 },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WeightFn {
    /// McGuire & Bavoil 2013, eq. (7).
    McGuireBavoil,
    /// Meshkin 2007: the premultiplied colours summed.
    Meshkin,
    /// Bavoil & Myers 2008: the weighted average.
    Average,
}

impl WeightFn {
    pub const NAMES: [&'static str; 3] = ["mcguire_bavoil", "meshkin", "average"];
    pub const ALL: [Self; 3] = [Self::McGuireBavoil, Self::Meshkin, Self::Average];
}

/// The accumulation format of weighted blended transparency.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccumFormat {
    Rgba16Float,
    Rgba32Float,
}

impl AccumFormat {
    pub const NAMES: [&'static str; 2] = ["rgba16float", "rgba32float"];
    pub const ALL: [Self; 2] = [Self::Rgba16Float, Self::Rgba32Float];
}

/// Most layers, samples and fragments a pixel a method takes: each is a
/// pass, a frame or a slot of a per-pixel array the resolve sorts.
pub const MAX_TRANSPARENCY_LAYERS: u32 = 64;

impl TransparencyMethod {
    pub const NAMES: [&'static str; 9] = [
        "sorted",
        "unsorted",
        "under",
        "screen_door",
        "alpha_to_coverage",
        "stochastic",
        "depth_peeling",
        "weighted",
        "per_pixel_list",
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::Sorted => "sorted",
            Self::Unsorted => "unsorted",
            Self::Under => "under",
            Self::ScreenDoor => "screen_door",
            Self::AlphaToCoverage => "alpha_to_coverage",
            Self::Stochastic { .. } => "stochastic",
            Self::DepthPeeling { .. } => "depth_peeling",
            Self::Weighted { .. } => "weighted",
            Self::PerPixelList { .. } => "per_pixel_list",
        }
    }

    /// Whether the method composites additive objects (the others resolve
    /// coverage, which an additive surface does not have).
    pub fn takes_additive(self) -> bool {
        matches!(self, Self::Sorted | Self::Unsorted | Self::Under)
    }
}

const FIELDS: [&str; 7] = [
    "method",
    "layers",
    "samples",
    "seed",
    "weight",
    "format",
    "max_fragments",
];

/// `[output.transparency]`; `None` after an error.
pub(crate) fn transparency(c: &mut Ctx<'_>, table: &Spanned<AaTable>) -> Option<Transparency> {
    let t = table.get_ref();
    let get = |k: &str| t.iter().find(|(n, _)| n.get_ref() == k).map(|(_, v)| v);
    if let Some(k) = t.keys().find(|k| !FIELDS.contains(&k.get_ref().as_str())) {
        let loc = c.loc(k);
        c.errors.push(SceneError::Unknown {
            what: "transparency field",
            name: k.get_ref().clone(),
            loc,
            help: suggestion(k.get_ref(), FIELDS),
        });
        return None;
    }
    let name = |c: &mut Ctx<'_>, k: &str, names: &[&str]| -> Option<Option<(usize, Loc)>> {
        match get(k) {
            None => Some(None),
            Some(v) => match v.get_ref() {
                Value::String(s) => match names.iter().position(|n| n == s) {
                    Some(i) => Some(Some((i, c.loc(v)))),
                    None => {
                        c.invalid(
                            v,
                            format!("unknown transparency {k} `{s}`"),
                            Some(&suggestion(s, names.iter().copied())),
                        );
                        None
                    }
                },
                other => {
                    c.invalid(
                        v,
                        format!("transparency `{k}` is a string, not {}", other.type_str()),
                        None,
                    );
                    None
                }
            },
        }
    };
    let count = |c: &mut Ctx<'_>, k: &str, default: u32, max: u32| -> Option<u32> {
        match get(k) {
            None => Some(default),
            Some(v) => match v.get_ref() {
                Value::Integer(i) if *i >= 1 && *i <= max as i64 => Some(*i as u32),
                Value::Integer(i) => {
                    let why = match k {
                        "layers" => "each layer is one more pass over the blended objects",
                        "samples" => "each sample is one more frame",
                        _ => "each fragment is 32 bytes of every pixel",
                    };
                    c.invalid(
                        v,
                        format!("transparency `{k}` takes 1 to {max}, not {i}"),
                        Some(why),
                    );
                    None
                }
                other => {
                    c.invalid(
                        v,
                        format!(
                            "transparency `{k}` is a whole number, not {}",
                            other.type_str()
                        ),
                        None,
                    );
                    None
                }
            },
        }
    };
    let (m, method_loc) =
        name(c, "method", &TransparencyMethod::NAMES)?.unwrap_or((0, c.loc(table)));
    if !only_fields_read(c, t, m) {
        return None;
    }
    let max = MAX_TRANSPARENCY_LAYERS;
    let method = match m {
        0 => TransparencyMethod::Sorted,
        1 => TransparencyMethod::Unsorted,
        2 => TransparencyMethod::Under,
        3 => TransparencyMethod::ScreenDoor,
        4 => TransparencyMethod::AlphaToCoverage,
        5 => {
            let samples = count(c, "samples", 8, max)?;
            let seed = match get("seed") {
                None => 1,
                Some(v) => match v.get_ref() {
                    Value::Integer(i) if *i >= 0 => *i as u64,
                    other => {
                        c.invalid(
                            v,
                            format!(
                                "`seed` is a whole number of at least 0, not {}",
                                other.type_str()
                            ),
                            None,
                        );
                        return None;
                    }
                },
            };
            TransparencyMethod::Stochastic { samples, seed }
        }
        6 => TransparencyMethod::DepthPeeling {
            layers: count(c, "layers", 4, max)?,
        },
        7 => TransparencyMethod::Weighted {
            weight: name(c, "weight", &WeightFn::NAMES)?
                .map_or(WeightFn::McGuireBavoil, |(i, _)| WeightFn::ALL[i]),
            format: name(c, "format", &AccumFormat::NAMES)?
                .map_or(AccumFormat::Rgba16Float, |(i, _)| AccumFormat::ALL[i]),
        },
        _ => TransparencyMethod::PerPixelList {
            max_fragments: count(c, "max_fragments", 16, max)?,
        },
    };
    Some(Transparency {
        method,
        loc: method_loc,
    })
}

/// Fields the method (by index in `TransparencyMethod::NAMES`) does not
/// read are an error, not ignored.
fn only_fields_read(c: &mut Ctx<'_>, t: &AaTable, m: usize) -> bool {
    let reads: &[&str] = match m {
        5 => &["samples", "seed"],
        6 => &["layers"],
        7 => &["weight", "format"],
        8 => &["max_fragments"],
        _ => &[],
    };
    if let Some(k) = t
        .keys()
        .find(|k| k.get_ref() != "method" && !reads.contains(&k.get_ref().as_str()))
    {
        let help = if reads.is_empty() {
            format!("`{}` has no parameters", TransparencyMethod::NAMES[m])
        } else {
            format!(
                "`{}` reads {}",
                TransparencyMethod::NAMES[m],
                reads
                    .iter()
                    .map(|r| format!("`{r}`"))
                    .collect::<Vec<_>>()
                    .join(" and ")
            )
        };
        c.invalid(
            k,
            format!(
                "`{}` does not apply to transparency method `{}`",
                k.get_ref(),
                TransparencyMethod::NAMES[m]
            ),
            Some(&help),
        );
        return false;
    }
    true
}

/// Why a transparency method and an antialiasing method cannot run
/// together, with what to do; `None` where they can.
fn conflict(t: &TransparencyMethod, aa: Option<&AaMethod>) -> Option<(String, &'static str)> {
    let msaa = matches!(aa, Some(AaMethod::Msaa { samples }) if *samples > 1);
    let frames = matches!(aa, Some(AaMethod::Ssaa(_) | AaMethod::Accumulation(_)));
    match t {
        TransparencyMethod::AlphaToCoverage if !msaa => Some((
            "alpha to coverage needs a multisampled target".to_string(),
            "add `[output.antialias]` with `method = \"msaa\"` and `samples = 4`",
        )),
        TransparencyMethod::Under
        | TransparencyMethod::DepthPeeling { .. }
        | TransparencyMethod::Weighted { .. }
        | TransparencyMethod::PerPixelList { .. }
        | TransparencyMethod::Stochastic { .. }
            if msaa =>
        {
            Some((
                format!("transparency method `{}` does not run on a multisampled target", t.name()),
                "antialias it with `ssaa`, `accumulation` or `morphological`, or use a method that runs multisampled: sorted, unsorted, screen_door, alpha_to_coverage",
            ))
        }
        TransparencyMethod::Stochastic { .. } if frames => Some((
            "stochastic transparency renders frames of its own: it does not combine with supersampling".to_string(),
            "raise its `samples` instead, or use another method",
        )),
        _ => None,
    }
}

/// Replaces a scene's antialiasing (`glaze render --antialias`), checked
/// against its transparency as the scene's own is; a conflict is reported
/// at `at`, where the override was written, and the scene is unchanged.
pub fn override_antialias(
    scene: &mut Scene,
    aa: Option<Antialias>,
    at: Loc,
) -> Result<(), Vec<SceneError>> {
    let t = &scene.output.transparency;
    if let Some((message, help)) = conflict(&t.method, aa.as_ref().map(|a| &a.method)) {
        return Err(vec![SceneError::Invalid {
            loc: aa.map_or(at, |a| a.loc),
            message: format!(
                "{message} (the scene's transparency is `{}`)",
                t.method.name()
            ),
            // The scene's help names its fields; here the flag is the fix.
            help: Some(match t.method {
                TransparencyMethod::AlphaToCoverage => "use `--antialias msaa:4`".into(),
                _ => help.into(),
            }),
        }]);
    }
    scene.output.antialias = aa;
    Ok(())
}

/// What the method needs of the rest of the scene.
pub(crate) fn check(c: &mut Ctx<'_>, output: &Output, objects: &[Object]) {
    let t = &output.transparency;
    let aa = output.antialias.as_ref().map(|a| &a.method);
    if let Some((message, help)) = conflict(&t.method, aa) {
        c.errors.push(SceneError::Invalid {
            loc: t.loc.clone(),
            message,
            help: Some(help.into()),
        });
    }
    for o in objects
        .iter()
        .filter(|o| o.alpha_mode == AlphaMode::Straight)
    {
        let loc = o.alpha_mode_loc.clone().unwrap_or_else(|| o.loc.clone());
        if o.blend == Blend::Opaque {
            c.errors.push(SceneError::Invalid {
                loc,
                message: "`alpha_mode` applies to blended objects, and this one is opaque".into(),
                help: Some("add `blend = \"over\"`, or remove `alpha_mode`".into()),
            });
        } else if !matches!(
            t.method,
            TransparencyMethod::Sorted | TransparencyMethod::Unsorted
        ) {
            c.errors.push(SceneError::Invalid {
                loc,
                message: format!(
                    "transparency method `{}` composites premultiplied colour, and this object asks for straight",
                    t.method.name()
                ),
                help: Some(
                    "straight alpha is blended directly, by `sorted` or `unsorted`; remove `alpha_mode` for the others"
                        .into(),
                ),
            });
        }
    }
    if !t.method.takes_additive() {
        for o in objects.iter().filter(|o| o.blend == Blend::Additive) {
            c.errors.push(SceneError::Invalid {
                loc: o.blend_loc.clone().unwrap_or_else(|| o.loc.clone()),
                message: format!(
                    "transparency method `{}` resolves coverage, and an additive object has none",
                    t.method.name()
                ),
                help: Some("draw additive objects with `sorted`, `unsorted` or `under`".into()),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_are_named_in_order() {
        assert_eq!(
            TransparencyMethod::Sorted.name(),
            TransparencyMethod::NAMES[0]
        );
        assert_eq!(
            TransparencyMethod::PerPixelList { max_fragments: 1 }.name(),
            TransparencyMethod::NAMES[8]
        );
        assert!(!TransparencyMethod::ScreenDoor.takes_additive());
    }
}
