//! `[output.antialias]`: the antialiasing a scene asks for, read with a
//! span per field so that every error points at the field in question,
//! and on its own for overrides (`glaze render --antialias`).

use std::collections::BTreeMap;

use glaze_diag::{FileId, Loc, suggestion};
use serde::Deserialize;
use toml::{Spanned, Value};

use crate::ctx::{Ctx, num};
use crate::{AaMethod, Antialias, Morphological, SceneError, Supersampling};

/// `[output.antialias]`, field by field with spans.
pub(crate) type AaTable = BTreeMap<Spanned<String>, Spanned<Value>>;

#[derive(Deserialize)]
pub(crate) struct AaDoc {
    pub(crate) output: Option<AaOutput>,
}

#[derive(Deserialize)]
pub(crate) struct AaOutput {
    pub(crate) antialias: Option<Spanned<AaTable>>,
    pub(crate) transparency: Option<Spanned<AaTable>>,
}

/// An `[output.antialias]` table on its own (`text` holds its fields, as
/// in a scene: `method = "ssaa"`, ...), for overrides such as `glaze
/// render --antialias`. `Ok(None)` for `method = "none"`.
pub fn parse_antialias(file: FileId, text: &str) -> Result<Option<Antialias>, Vec<SceneError>> {
    #[derive(Deserialize)]
    struct Doc {
        antialias: Spanned<AaTable>,
    }
    const HEADER: &str = "[antialias]\n";
    let doc: Doc = toml::from_str(&format!("{HEADER}{text}")).map_err(|e| {
        let r = e.span().unwrap_or(0..0);
        vec![SceneError::Toml {
            loc: Loc::new(
                file,
                r.start.saturating_sub(HEADER.len())..r.end.saturating_sub(HEADER.len()),
            ),
            message: format!("invalid antialias fields: {}", e.message().trim_end()),
        }]
    })?;
    let mut errors = Vec::new();
    let mut c = Ctx {
        file,
        errors: &mut errors,
        shift: HEADER.len(),
    };
    let aa = antialias(&mut c, &doc.antialias);
    match aa {
        Some(aa) if errors.is_empty() => Ok(aa),
        _ => Err(errors),
    }
}

/// `[output.antialias]`: `Some(None)` for `method = "none"`, `None` after
/// an error. Errors point at the field in question.
pub(crate) fn antialias(c: &mut Ctx<'_>, table: &Spanned<AaTable>) -> Option<Option<Antialias>> {
    let t = table.get_ref();
    let methods = ["none", "ssaa", "msaa", "accumulation", "morphological"];
    let fields: &[&str] = &[
        "method",
        "pattern",
        "samples",
        "filter",
        "radius",
        "seed",
        "threshold",
        "relative_threshold",
        "subpixel",
    ];
    let get = |k: &str| t.iter().find(|(n, _)| n.get_ref() == k).map(|(_, v)| v);
    if let Some(k) = t.keys().find(|k| !fields.contains(&k.get_ref().as_str())) {
        let loc = c.loc(k);
        c.errors.push(SceneError::Unknown {
            what: "antialias field",
            name: k.get_ref().clone(),
            loc,
            help: suggestion(k.get_ref(), fields.iter().copied()),
        });
        return None;
    }
    let text = |c: &mut Ctx<'_>, k: &str| -> Option<Option<Spanned<String>>> {
        match get(k) {
            None => Some(None),
            Some(v) => match v.get_ref() {
                Value::String(s) => Some(Some(Spanned::new(v.span(), s.clone()))),
                other => {
                    c.invalid(
                        v,
                        format!("antialias `{k}` is a string, not {}", other.type_str()),
                        None,
                    );
                    None
                }
            },
        }
    };
    let number = |c: &mut Ctx<'_>, k: &str| -> Option<Option<(f64, &Spanned<Value>)>> {
        match get(k) {
            None => Some(None),
            Some(v) => match v.get_ref() {
                Value::Integer(i) => Some(Some((*i as f64, v))),
                Value::Float(f) if f.is_finite() => Some(Some((*f, v))),
                other => {
                    c.invalid(
                        v,
                        format!(
                            "antialias `{k}` is a finite number, not {}",
                            other.type_str()
                        ),
                        None,
                    );
                    None
                }
            },
        }
    };
    let method_field = text(c, "method")?;
    let method = method_field
        .as_ref()
        .map_or("none", |m| m.get_ref().as_str())
        .to_string();
    if !methods.contains(&method.as_str()) {
        let m = method_field.as_ref().expect("a method was given");
        c.invalid(
            m,
            format!("unknown antialias method `{method}`"),
            Some(&suggestion(&method, methods)),
        );
        return None;
    }
    let samples = number(c, "samples")?;
    // Where an error about the samples, or the method as a whole, points.
    let samples_at = |c: &Ctx<'_>| match (samples, &method_field) {
        (Some((_, v)), _) => c.loc(v),
        (None, Some(m)) => c.loc(m),
        (None, None) => c.loc(table),
    };
    let whole = |x: f64| (x >= 1.0 && x.fract() == 0.0 && x <= u32::MAX as f64).then_some(x as u32);
    let method = match method.as_str() {
        "none" => return Some(None),
        "msaa" => {
            let n = samples.map_or(4.0, |s| s.0);
            match whole(n).filter(|n| [1, 2, 4, 8, 16].contains(n)) {
                Some(n) => AaMethod::Msaa { samples: n },
                None => {
                    let loc = samples_at(c);
                    c.errors.push(SceneError::Invalid {
                        loc,
                        message: format!("MSAA takes 1, 2, 4, 8 or 16 samples, not {n}"),
                        help: Some("the device may offer fewer; lavapipe offers 4".into()),
                    });
                    return None;
                }
            }
        }
        "morphological" => {
            // FXAA 3.11's quality defaults (edgeThresholdMin,
            // edgeThreshold, subpix).
            let mut values = [0.0833, 0.166, 0.75];
            for (k, value) in ["threshold", "relative_threshold", "subpixel"]
                .iter()
                .zip(values.iter_mut())
            {
                if let Some((x, v)) = number(c, k)? {
                    if !(0.0..=1.0).contains(&x) {
                        c.invalid(
                            v,
                            format!("antialias `{k}` lies in [0, 1], not {}", num(x)),
                            None,
                        );
                        return None;
                    }
                    *value = x;
                }
            }
            AaMethod::Morphological(Morphological {
                threshold: values[0],
                relative: values[1],
                subpixel: values[2],
            })
        }
        _ => {
            let pattern_field = text(c, "pattern")?;
            let pattern_name = pattern_field
                .as_ref()
                .map_or("grid", |p| p.get_ref().as_str())
                .to_string();
            let Some(pattern) = glaze_sampling::Pattern::parse(&pattern_name) else {
                let p = pattern_field.as_ref().expect("a pattern was given");
                c.invalid(
                    p,
                    format!("unknown sampling pattern `{pattern_name}`"),
                    Some(&suggestion(&pattern_name, glaze_sampling::Pattern::NAMES)),
                );
                return None;
            };
            let default_samples = match pattern {
                glaze_sampling::Pattern::Quincunx => 5,
                _ => 4,
            };
            let n = samples.map_or(default_samples as f64, |s| s.0);
            let Some(n) = whole(n) else {
                let loc = samples_at(c);
                c.errors.push(SceneError::Invalid {
                    loc,
                    message: format!("`samples` is a whole number of at least 1, not {n}"),
                    help: None,
                });
                return None;
            };
            if let Err(e) = glaze_sampling::samples(pattern, n, 0) {
                let loc = samples_at(c);
                c.errors.push(SceneError::Invalid {
                    loc,
                    message: e.to_string(),
                    help: (n > glaze_sampling::MAX_SAMPLES).then(|| {
                        format!(
                            "at most {} samples: each is a frame of the image, held at once for ssaa",
                            glaze_sampling::MAX_SAMPLES
                        )
                    }),
                });
                return None;
            }
            let filter = match (text(c, "filter")?, pattern.weighted()) {
                (None, true) => None,
                (Some(f), true) => {
                    c.invalid(
                        &f,
                        "pattern `quincunx` weighs its own samples; it takes no `filter`",
                        Some("remove `filter` (and `radius`)"),
                    );
                    return None;
                }
                (f, false) => {
                    let name = f
                        .as_ref()
                        .map_or("box", |f| f.get_ref().as_str())
                        .to_string();
                    let Some(fil) = glaze_sampling::Filter::parse(&name) else {
                        let f = f.as_ref().expect("a filter was given");
                        c.invalid(
                            f,
                            format!("unknown filter `{name}`"),
                            Some(&suggestion(&name, glaze_sampling::Filter::NAMES)),
                        );
                        return None;
                    };
                    let r = match number(c, "radius")? {
                        None => fil.default_radius(),
                        Some((r, v)) => {
                            if !(r > 0.0 && r <= 4.0) {
                                c.invalid(
                                    v,
                                    format!("a filter radius must be positive and at most 4 pixels, not {}", num(r)),
                                    Some("the support is radius pixels either side of the pixel centre; box takes 0.5 for the pixel itself"),
                                );
                                return None;
                            }
                            r
                        }
                    };
                    Some((fil, r))
                }
            };
            let seed = match number(c, "seed")? {
                None => 1,
                Some((x, v)) => {
                    if !(x >= 0.0 && x.fract() == 0.0 && x < 2f64.powi(53)) {
                        c.invalid(
                            v,
                            format!("`seed` is a whole number of at least 0, not {}", num(x)),
                            None,
                        );
                        return None;
                    }
                    x as u64
                }
            };
            let ss = Supersampling {
                pattern,
                samples: n,
                filter,
                seed,
            };
            // The pattern and the filter must make a resolve.
            if let Err(e) = glaze_sampling::samples(pattern, n, ss.seed)
                .and_then(|set| glaze_sampling::plan(&set, filter))
            {
                c.invalid(table, e.to_string(), None);
                return None;
            }
            if method == "ssaa" {
                AaMethod::Ssaa(ss)
            } else {
                AaMethod::Accumulation(ss)
            }
        }
    };
    let loc = samples_at(c);
    Some(Some(Antialias { method, loc }))
}
