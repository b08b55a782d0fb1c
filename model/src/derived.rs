//! What follows from a [`Model`]'s parameters, built by one function ([`Derived::new`]) and
//! kept by a caller that evaluates the model many times (the plant, at every stage of every
//! step): the arm in the articulated-body algorithm's link frames ([`aba::Chain`]: rigid
//! spatial inertias, bias-force coefficients, the constant part of the link transforms, the
//! links' D-H shapes) and the friction coefficients of Eq. 47 laid out term by term.
//!
//! A `Derived` owns a copy of the model it was built from, so it cannot go stale: to change a
//! parameter, change a [`Model`] and build a new `Derived` from it.

use crate::dynamics::aba;
use crate::friction::{self, FrictionTerms};
use crate::{Model, Vec7};

/// A model with everything derived from its parameters (see the module docs).
#[derive(Debug, Clone)]
pub struct Derived {
    model: Model,
    pub(crate) chain: aba::Chain,
    friction: FrictionTerms,
}

impl Derived {
    pub fn new(model: &Model) -> Derived {
        Derived { model: model.clone(), chain: aba::Chain::new(model), friction: FrictionTerms::new(&model.friction) }
    }

    /// The parameters this was built from.
    #[inline(always)]
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Friction torque Ff(dq) of Eq. 47 (N m) at joint rates dq (rad/s): bit for bit
    /// [`friction::friction_torque`] of the model's coefficients.
    #[inline]
    pub fn friction_torque(&self, dq: &Vec7) -> Vec7 {
        friction::friction_torque_terms(&self.friction, dq)
    }
}

impl PartialEq for Derived {
    /// Equal when built from equal models (everything else is a function of the model).
    fn eq(&self, o: &Derived) -> bool {
        self.model == o.model
    }
}
