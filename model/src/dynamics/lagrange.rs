//! Reference Lagrange formulation of the paper (Eqs. 9-15).
//! STUB (owner: dynamics).

use crate::{Mat7, Model, Vec7};

pub fn mass_matrix(model: &Model, q: &Vec7) -> Mat7 {
    let _ = (model, q);
    todo!("lagrange::mass_matrix")
}

pub fn coriolis_matrix(model: &Model, q: &Vec7, dq: &Vec7) -> Mat7 {
    let _ = (model, q, dq);
    todo!("lagrange::coriolis_matrix")
}

pub fn gravity(model: &Model, q: &Vec7) -> Vec7 {
    let _ = (model, q);
    todo!("lagrange::gravity")
}
