//! Which shader stages a template function can run in, from naga's IR.
//!
//! A variant evaluates a node in the fragment stage, in the vertex stage
//! (vertex lighting) or in the hoist compute shader (material-rate
//! nodes). Derivatives (`dpdx`, implicit-LOD sampling) and `discard`
//! exist only in the fragment stage, so such nodes stay per pixel and
//! cannot be vertex-lit; barriers and workgroup loads exist only in
//! compute shaders, which no node reaches, so a template with them is
//! rejected.

use naga::{Block, Expression, Function, Handle, Module, Statement};

/// What a function (with everything it calls) needs of its stage.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StageNeeds {
    /// Derivatives or `discard`: fragment stage only.
    pub fragment_only: Option<&'static str>,
    /// Barriers or workgroup loads: compute only.
    pub compute_only: Option<&'static str>,
}

impl StageNeeds {
    fn join(self, other: Self) -> Self {
        Self {
            fragment_only: self.fragment_only.or(other.fragment_only),
            compute_only: self.compute_only.or(other.compute_only),
        }
    }
}

fn own_needs(f: &Function) -> (StageNeeds, Vec<Handle<Function>>) {
    let mut needs = StageNeeds::default();
    for (_, e) in f.expressions.iter() {
        match e {
            Expression::Derivative { .. } => {
                needs.fragment_only = Some("derivatives (dpdx, dpdy, fwidth)")
            }
            Expression::ImageSample {
                level: naga::SampleLevel::Auto | naga::SampleLevel::Bias(_),
                ..
            } => needs.fragment_only = Some("implicit-LOD texture sampling"),
            _ => {}
        }
    }
    let mut calls = Vec::new();
    walk(&f.body, &mut needs, &mut calls);
    (needs, calls)
}

fn walk(block: &Block, needs: &mut StageNeeds, calls: &mut Vec<Handle<Function>>) {
    for s in block.iter() {
        match s {
            Statement::Kill => needs.fragment_only = Some("`discard`"),
            Statement::ControlBarrier(_) | Statement::MemoryBarrier(_) => {
                needs.compute_only = Some("barriers (workgroupBarrier, storageBarrier, ...)")
            }
            Statement::WorkGroupUniformLoad { .. } => {
                needs.compute_only = Some("workgroupUniformLoad")
            }
            Statement::Call { function, .. } => calls.push(*function),
            Statement::Block(b) => walk(b, needs, calls),
            Statement::If { accept, reject, .. } => {
                walk(accept, needs, calls);
                walk(reject, needs, calls);
            }
            Statement::Switch { cases, .. } => {
                for c in cases {
                    walk(&c.body, needs, calls);
                }
            }
            Statement::Loop {
                body, continuing, ..
            } => {
                walk(body, needs, calls);
                walk(continuing, needs, calls);
            }
            _ => {}
        }
    }
}

/// The needs of every function of a module, callees included (naga's
/// functions cannot recurse, so a fixed point over the call graph ends).
pub fn stage_needs(module: &Module) -> Vec<(Handle<Function>, StageNeeds)> {
    let own: Vec<(Handle<Function>, StageNeeds, Vec<Handle<Function>>)> = module
        .functions
        .iter()
        .map(|(h, f)| {
            let (n, c) = own_needs(f);
            (h, n, c)
        })
        .collect();
    let mut total: Vec<StageNeeds> = own.iter().map(|(_, n, _)| *n).collect();
    let index = |h: Handle<Function>| own.iter().position(|(x, _, _)| *x == h);
    loop {
        let mut changed = false;
        for (i, (_, _, calls)) in own.iter().enumerate() {
            let mut t = total[i];
            for c in calls {
                if let Some(j) = index(*c) {
                    t = t.join(total[j]);
                }
            }
            if t != total[i] {
                total[i] = t;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    own.iter().map(|(h, _, _)| *h).zip(total).collect()
}
