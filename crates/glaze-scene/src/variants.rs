//! What a scene asks of the variant compiler, per object: its material's
//! variant in the workflow of the scene's output and in the fragment
//! output form its transparency method composites. One definition for the
//! renderer (which draws it) and `glaze build --scene` (which builds
//! exactly it, with no GPU stack).

use glaze_graph::{FragmentOutput, Weight};
use glaze_key::Workflow;
use glaze_template::Library;

use crate::{AlphaMode, Blend, Scene, TransparencyMethod, WeightFn, Workflow as SceneWorkflow};

impl Scene {
    /// The form object `i`'s variant writes: opaque for an opaque object
    /// (and for every object of a scene with none blended), else what
    /// the scene's transparency method composites.
    pub fn fragment_output(&self, i: usize) -> FragmentOutput {
        let o = &self.objects[i];
        if o.blend == Blend::Opaque {
            return match o.alpha_cutoff {
                Some(_) => FragmentOutput::Cutout,
                None => FragmentOutput::Opaque,
            };
        }
        match self.output.transparency.method {
            TransparencyMethod::Sorted | TransparencyMethod::Unsorted => match o.alpha_mode {
                AlphaMode::Premultiplied => FragmentOutput::Premultiplied,
                AlphaMode::Straight => FragmentOutput::Straight,
            },
            TransparencyMethod::Under => FragmentOutput::Premultiplied,
            TransparencyMethod::ScreenDoor => FragmentOutput::ScreenDoor,
            TransparencyMethod::Stochastic { .. } => FragmentOutput::Stochastic,
            TransparencyMethod::AlphaToCoverage => FragmentOutput::Straight,
            TransparencyMethod::DepthPeeling { .. } => FragmentOutput::Peel,
            TransparencyMethod::Weighted { weight, .. } => FragmentOutput::Weighted(match weight {
                WeightFn::McGuireBavoil => Weight::McGuireBavoil,
                WeightFn::Meshkin => Weight::Meshkin,
                WeightFn::Average => Weight::Average,
            }),
            TransparencyMethod::PerPixelList { .. } => FragmentOutput::List,
        }
    }

    /// The workflow its variants shade in: linear, or encoded with the
    /// output's encoding (`None` if `library` lacks it: a scene checked
    /// against another project).
    pub fn workflow(&self, library: &Library) -> Option<Workflow> {
        match self.output.workflow {
            SceneWorkflow::Linear => Some(Workflow::Linear),
            SceneWorkflow::Encoded => library.workflow(Some(&self.output.encoding)),
        }
    }
}
