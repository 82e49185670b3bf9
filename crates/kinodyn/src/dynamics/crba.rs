//! Composite-rigid-body algorithm for the mass matrix (Walker & Orin 1982;
//! Featherstone 2008 sec. 6.2), in body frames.

use super::{parent_body_transforms, subspace};
use crate::data::Data;
use crate::math::DMat;
use crate::model::Model;

/// The joint-space mass matrix M(q) (n x n, symmetric positive definite for
/// a model with mass), including each drive's reflected rotor inertia on the
/// diagonal. Writes and returns `data.mass_matrix` (both triangles).
///
/// Composite inertias `Ic_i = I_i + sum of Ic_child` are formed tip to base;
/// then `M_ij = S_j^T X_j..i^* (Ic_i S_i)` for every ancestor j of i. Cost
/// O(n d), d the depth of the tree; no allocation.
///
/// # Panics
/// If `q.len() != model.dof()`.
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DMat {
    let n = model.dof();
    parent_body_transforms(model, data, q);
    for i in 0..n {
        data.composite[i] = *model.body_inertia(i);
    }
    for i in (0..n).rev() {
        if let Some(p) = model.joints()[i].parent {
            let moved = data.composite[i].transformed(&data.t_parent_body[i]);
            data.composite[p] += moved;
        }
    }
    data.mass_matrix.fill(0.0);
    for i in 0..n {
        let (s_w, s_v) = subspace(model, i);
        // the force (moment about the origin, force) that accelerates the composite body along S_i
        let (mut fn_, mut ff) = data.composite[i].momentum(&s_w, &s_v);
        data.mass_matrix[(i, i)] =
            s_w.dot(&fn_) + s_v.dot(&ff) + model.joints()[i].drive.armature();
        let mut j = i;
        while let Some(p) = model.joints()[j].parent {
            let t = data.t_parent_body[j];
            ff = t.rotation * ff;
            fn_ = t.rotation * fn_ + t.translation.cross(&ff);
            j = p;
            let (sj_w, sj_v) = subspace(model, j);
            let m = sj_w.dot(&fn_) + sj_v.dot(&ff);
            data.mass_matrix[(i, j)] = m;
            data.mass_matrix[(j, i)] = m;
        }
    }
    &data.mass_matrix
}
