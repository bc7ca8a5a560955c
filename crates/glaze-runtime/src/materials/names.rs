//! Names to handles: a material, its feature values and its lights by
//! name, checked against the project, and the `EmbedError` a mistake in
//! them is (located at the material's declaration where there is one).

use glaze_compile::{Count, LightKey, VariantKey};
use glaze_diag::{Diagnostic, Label, Loc, ToDiagnostic, suggestion};
use glaze_graph::FragmentOutput;

use super::embed::{MaterialHandle, VariantHandle};
use super::{Materials, ParamsWriter, Served};
use crate::RuntimeError;

/// A mistake in what an engine asked for: a name the project does not
/// have (with the nearest it does), a value outside what it declares.
/// Where the project declares the thing asked about, the diagnostic
/// points at that declaration.
#[derive(Debug, thiserror::Error)]
pub enum EmbedError {
    /// A variant that reads a texture parameter was given no texture for it.
    #[error(
        "`{variant}` binds texture `{texture}`: give its view and sampler to `material_bind_group_textured` (glaze_runtime::upload_texture and create_sampler make them)"
    )]
    MissingTexture { variant: String, texture: String },
    #[error("the project has no material `{name}`; {help}")]
    UnknownMaterial { name: String, help: String },
    #[error("material `{material}` has no feature `{feature}`; {help}")]
    UnknownFeature {
        material: String,
        feature: String,
        help: String,
        loc: Loc,
    },
    #[error(
        "feature `{feature}` of material `{material}` has no value `{value}`: it takes {values}"
    )]
    UnknownValue {
        material: String,
        feature: String,
        value: String,
        values: String,
        loc: Loc,
    },
    #[error("feature `{feature}` of material `{material}` is set twice")]
    RepeatedFeature {
        material: String,
        feature: String,
        loc: Loc,
    },
    #[error("the project's library has no light configuration `{name}`; {help}")]
    UnknownLight { name: String, help: String },
    #[error(
        "light configuration `{config}` is given twice{}",
        spelled(first, again)
    )]
    RepeatedLight {
        config: String,
        first: String,
        again: String,
    },
    #[error("{message}")]
    Lights { message: String, loc: Loc },
    #[error(
        "material `{material}` with lights {lights} casts shadows, which need glaze's shadow pass: draw it with `Renderer`"
    )]
    Shadowed {
        material: String,
        lights: String,
        loc: Loc,
    },
    #[error("material `{material}` has no parameter `{name}`; {help}")]
    UnknownParam {
        material: String,
        name: String,
        help: String,
    },
    #[error("parameter `{name}` of material `{material}`: {message}")]
    ParamValue {
        material: String,
        name: String,
        message: String,
    },
    #[error("light kind `{kind}` has no field `{field}`; {help}")]
    UnknownLightField {
        kind: String,
        field: String,
        help: String,
    },
    #[error("field `{field}` of a `{kind}` light: {message}")]
    LightValue {
        kind: String,
        field: String,
        message: String,
    },
    #[error("this handle was not made by these materials")]
    ForeignHandle,
    #[error(
        "these parameter bytes are laid out for material `{writer}`, not as the variant of `{variant}` reads them: make them with `params(variant)`"
    )]
    ParamsOfAnother { writer: String, variant: String },
    #[error(
        "the variant of `{material}` reads its {kinds} light counts at run time: size its light blocks with `lights_for(variant, counts)`"
    )]
    DynamicLights { material: String, kinds: String },
    #[error(
        "the variant is compiled for exactly {exact} `{config}` light(s), and {given} are given"
    )]
    LightCount {
        config: String,
        exact: u32,
        given: u32,
    },
}

/// How a configuration given twice was spelled, where the two differ
/// (`point` and `point:inverse_square`).
fn spelled(first: &str, again: &str) -> String {
    if first == again {
        String::new()
    } else {
        format!(": as `{first}` and as `{again}`")
    }
}

impl EmbedError {
    /// The mistake rendered codespan-style, at the material's declaration
    /// where there is one (as [`crate::RuntimeError::render`]).
    pub fn render(&self, project: &glaze_compile::Project) -> String {
        project.sources.render(&[self.to_diagnostic()])
    }
}

impl ToDiagnostic for EmbedError {
    fn to_diagnostic(&self) -> Diagnostic {
        let d = Diagnostic::error().with_message(self.to_string());
        let label =
            |loc: &Loc, what: &str| -> Vec<Label<glaze_diag::FileId>> { vec![loc.primary(what)] };
        match self {
            Self::UnknownFeature { loc, .. } => {
                d.with_labels(label(loc, "the material declared here"))
            }
            Self::UnknownValue { loc, .. } | Self::RepeatedFeature { loc, .. } => {
                d.with_labels(label(loc, "the feature declared here"))
            }
            Self::Lights { loc, .. } => d.with_labels(label(loc, "the lights it takes")),
            Self::Shadowed { loc, .. } => d.with_labels(label(loc, "the material declared here")),
            _ => d,
        }
    }
}

impl Materials {
    /// A material by name.
    pub fn material(&self, name: &str) -> Result<MaterialHandle, EmbedError> {
        self.keys
            .index(name)
            .map(|index| MaterialHandle {
                owner: self.id,
                index,
            })
            .ok_or_else(|| EmbedError::UnknownMaterial {
                name: name.to_string(),
                help: suggestion(
                    name,
                    self.project.materials.concrete().map(|m| m.name.as_str()),
                ),
            })
    }

    /// The variant of `material` with feature values by name (bool
    /// features take `true` or `false`; a feature not named takes its
    /// default) and light counts by configuration (`point`,
    /// `spot:windowed:frostbite`, ...; a configuration not named has no
    /// lights). Compiled now if it is not cached: resolve handles before
    /// the frame loop, and reuse them.
    pub fn variant_handle(
        &mut self,
        material: MaterialHandle,
        features: &[(&str, &str)],
        lights: &[(&str, u32)],
    ) -> Result<VariantHandle, RuntimeError> {
        self.variant_handle_for(material, features, lights, FragmentOutput::Opaque)
    }

    /// As [`Materials::variant_handle`], its fragment writing `output` (e.g.
    /// premultiplied alpha for a blended pass).
    pub fn variant_handle_for(
        &mut self,
        material: MaterialHandle,
        features: &[(&str, &str)],
        lights: &[(&str, u32)],
        output: FragmentOutput,
    ) -> Result<VariantHandle, RuntimeError> {
        let (values, light_key) = self.resolve_names(material, features, lights)?;
        let (key, _) = self.variant_for(
            material.index,
            &values,
            light_key,
            glaze_compile::Workflow::Linear,
            output,
        )?;
        Ok(self.handle_of_key(key))
    }

    /// As [`Materials::variant_handle`], never compiling on the caller's
    /// thread when it can be helped: with `MaterialsOptions::fallback`, a
    /// miss of an exact variant whose dynamic variant (same material,
    /// features and configurations) is cached answers that one's handle
    /// with [`Served::Fallback`] — draw with it this frame, writing its
    /// lights with [`Materials::lights_for`] — while the exact variant
    /// compiles on the worker thread. Call [`Materials::poll_compiled`]
    /// once a frame and ask again: the exact handle comes back as
    /// [`Served::Cached`] once it is ready. Without the option, or when
    /// the dynamic variant is not cached either, the exact variant is
    /// compiled now ([`Served::Compiled`]) and the dynamic one goes to the
    /// worker, ready for the next light count.
    pub fn variant_handle_served(
        &mut self,
        material: MaterialHandle,
        features: &[(&str, &str)],
        lights: &[(&str, u32)],
    ) -> Result<(VariantHandle, Served), RuntimeError> {
        let (values, light_key) = self.resolve_names(material, features, lights)?;
        let (key, served) = self.variant_served(
            material.index,
            &values,
            light_key,
            glaze_compile::Workflow::Linear,
            FragmentOutput::Opaque,
        )?;
        Ok((self.handle_of_key(key), served))
    }

    /// The handle of a cached variant's key, made on first need.
    fn handle_of_key(&mut self, key: VariantKey) -> VariantHandle {
        let index = match self.handle_of.get(&key) {
            Some(&i) => i,
            None => {
                // Handles are u32 indices; a project has fewer variants
                // than that in memory long before.
                let i = u32::try_from(self.handles.len()).expect("fewer than 2^32 handles");
                self.handles.push(key);
                self.handle_of.insert(key, i);
                i
            }
        };
        VariantHandle {
            owner: self.id,
            index,
        }
    }

    /// Feature value indices and the lights part of the key, checked.
    fn resolve_names(
        &self,
        material: MaterialHandle,
        features: &[(&str, &str)],
        lights: &[(&str, u32)],
    ) -> Result<(Vec<usize>, LightKey), EmbedError> {
        let values = self.resolve_features(material, features)?;
        let (name, m) = self.material_of(material)?;
        let lib = &self.project.library;
        let mut counts = Vec::with_capacity(lights.len());
        let mut named: Vec<(usize, &str)> = Vec::with_capacity(lights.len());
        for &(config, n) in lights {
            let slot = self.config_slot(config)?;
            if let Some(&(_, first)) = named.iter().find(|(s, _)| *s == slot) {
                return Err(EmbedError::RepeatedLight {
                    config: lib.configs[slot].label.clone(),
                    first: first.to_string(),
                    again: config.to_string(),
                });
            }
            named.push((slot, config));
            counts.push((slot, n));
        }
        let key = self
            .keys
            .lights(lib, material.index, &counts)
            .map_err(|e| EmbedError::Lights {
                message: e.to_string(),
                loc: m.lights.loc.clone().unwrap_or(m.loc.clone()),
            })?;
        let shadowed: Vec<&str> = key
            .iter()
            .filter(|(slot, c)| *c != Count::Exact(0) && lib.configs[*slot].shadow.is_some())
            .map(|(slot, _)| lib.configs[slot].label.as_str())
            .collect();
        if !shadowed.is_empty() {
            return Err(EmbedError::Shadowed {
                material: name.to_string(),
                lights: shadowed.join(", "),
                loc: m.loc.clone(),
            });
        }
        Ok((values, key))
    }

    /// The slot of a light configuration named by its label or id.
    pub(super) fn config_slot(&self, config: &str) -> Result<usize, EmbedError> {
        let lib = &self.project.library;
        lib.config(config)
            .map(|(slot, _)| slot)
            .ok_or_else(|| EmbedError::UnknownLight {
                name: config.to_string(),
                help: suggestion(
                    config,
                    lib.configs
                        .iter()
                        .flat_map(|c| [c.label.as_str(), c.id.as_str()]),
                ),
            })
    }

    /// A material's handle checked: its name and material.
    pub(super) fn material_of(
        &self,
        material: MaterialHandle,
    ) -> Result<(&str, &glaze_material::Material), EmbedError> {
        if material.owner != self.id {
            return Err(EmbedError::ForeignHandle);
        }
        let name = self
            .keys
            .name(material.index)
            .ok_or(EmbedError::ForeignHandle)?;
        let m = self
            .project
            .materials
            .get(name)
            .ok_or(EmbedError::ForeignHandle)?;
        Ok((name, m))
    }

    /// Feature value indices for `(axis, value)` names, checked; the
    /// default where an axis is not named.
    fn resolve_features(
        &self,
        material: MaterialHandle,
        features: &[(&str, &str)],
    ) -> Result<Vec<usize>, EmbedError> {
        let (name, m) = self.material_of(material)?;
        let mut values: Vec<Option<usize>> = vec![None; m.features.len()];
        for &(feature, value) in features {
            let Some(i) = m.features.iter().position(|f| f.name == feature) else {
                return Err(EmbedError::UnknownFeature {
                    material: name.to_string(),
                    feature: feature.to_string(),
                    help: suggestion(feature, m.features.iter().map(|f| f.name.as_str())),
                    loc: m.loc.clone(),
                });
            };
            let f = &m.features[i];
            if values[i].is_some() {
                return Err(EmbedError::RepeatedFeature {
                    material: name.to_string(),
                    feature: feature.to_string(),
                    loc: f.loc.clone(),
                });
            }
            let Some(v) = f.values.iter().position(|x| x == value) else {
                return Err(EmbedError::UnknownValue {
                    material: name.to_string(),
                    feature: feature.to_string(),
                    value: value.to_string(),
                    values: f
                        .values
                        .iter()
                        .map(|v| format!("`{v}`"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    loc: f.loc.clone(),
                });
            };
            values[i] = Some(v);
        }
        Ok(values
            .iter()
            .zip(&m.features)
            .map(|(v, f)| v.unwrap_or(f.default))
            .collect())
    }

    /// The parameter bytes to draw `variant` with for an object of these
    /// feature values: its `params`, and where it is an ubershader (what
    /// `variant_handle_served` hands out as `Served::Ubershader`) the
    /// values its dynamic axes read.
    pub fn params_served(
        &self,
        variant: VariantHandle,
        material: MaterialHandle,
        features: &[(&str, &str)],
    ) -> Result<ParamsWriter, EmbedError> {
        let values = self.resolve_features(material, features)?;
        let mut w = self.params(variant)?;
        w.put_features(self.info(variant)?, &values);
        Ok(w)
    }
}
