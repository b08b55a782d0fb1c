//! Controller gains, one entry per joint, with the documented defaults (SPEC.md "A starting
//! point known to work", then tuned; see control/README.md).

use crate::fuzzy::{FuzzySets, NSETS};
use crate::method::Method;
use crate::reaching_law::FastReachingGains;
use crate::tsmc_leso::TsmcGains;
use hydroarm_model::{dynamics, Model, ModelError, Vec7, N};

/// Default observer injection gain (rad/s^2).
pub const EPS_DEFAULT: f64 = 60.0;

/// Every parameter of the controller. Plain data: the FMU maps each field to FMI parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerParams {
    /// Control law.
    pub method: Method,
    /// Diagonal of C in s = de + C e (1/s). Eq. 31
    pub c: Vec7,
    /// Fast reaching law Eq. 40 in acceleration units (its torque is D(q) times it):
    /// k1 > k2 (rad/s^2 per (rad/s)^lambda), k3 (1/s). Defaults 5, 2, 20, i.e. 5 D_ii, 2 D_ii,
    /// 20 D_ii on the diagonal in torque units (SPEC.md).
    pub k1: Vec7,
    pub k2: Vec7,
    pub k3: Vec7,
    /// Exponents for |s| >= 1 (lambda1 > mu1 > 1) and |s| < 1 (0 < lambda2 < mu2 < 1).
    pub lambda1: Vec7,
    pub mu1: Vec7,
    pub lambda2: Vec7,
    pub mu2: Vec7,
    /// Linear layer of the fast reaching law for the sampled implementation (rad/s); 0 = Eq. 40
    /// exactly. Default 1e-4 (see [`crate::reaching_law::fast_reaching`]).
    pub rl_layer: Vec7,
    /// Observer injection gain eps (rad/s^2), u = -eps sign(sigma). Eq. 34
    pub eps: Vec7,
    /// Observer boundary layer (rad/s): sign(sigma) -> sat(sigma/layer); 0 = pure sign.
    /// Default 2 eps h with h = 1 ms (see [`crate::observer`]).
    pub eps_layer: Vec7,
    /// Observer low-pass time constant gamma (s). Eq. 35
    pub gamma: Vec7,
    /// Fuzzy set centres (rad/s) per joint. Eq. 39
    pub fuzzy_centres: [[f64; NSETS]; N],
    /// Fuzzy set width (rad/s) per joint. Eq. 39
    pub fuzzy_width: Vec7,
    /// Fuzzy adaptation constant rho_i of `d eta_i/dt = -s_i xi_i / rho_i` (eta in N m, s in
    /// rad/s, so rho in rad/(N m)). Default 5e-4 / D_ii (rate 1/rho = 2000 D_ii, tuned: see control/README.md).
    /// Eq. 37
    pub fuzzy_rho: Vec7,
    /// Traditional SMC (smc_exp): `ds/dt = -k_sw sat(s/phi) - k s`, torque D(q) times it;
    /// k_sw (rad/s^2), k (1/s), boundary layer phi (rad/s).
    pub exp_k_sw: Vec7,
    pub exp_k: Vec7,
    pub exp_phi: Vec7,
    /// tsmc_leso surface `s_t = e + a sig(e)^p + b sig(de)^r`: a (rad^(1-p)), p > r,
    /// b (rad^(1-r) s^r), 1 < r < 2.
    pub tsmc_a: Vec7,
    pub tsmc_p: Vec7,
    pub tsmc_b: Vec7,
    pub tsmc_r: Vec7,
    /// tsmc_leso reaching `v = -ks s_t - kt sig(s_t)^kappa` (rad/s^2 per rad, per rad^kappa).
    pub tsmc_ks: Vec7,
    pub tsmc_kt: Vec7,
    pub tsmc_kappa: Vec7,
    /// LESO bandwidth omega_o (rad/s); gains (3 w, 3 w^2, w^3).
    pub leso_omega: Vec7,
    /// Explicit-Euler sub-steps of the LESO per controller step (>= 1).
    pub leso_substeps: usize,
    /// Torque limits |tau_i| <= tau_max_i (N m).
    pub tau_max: Vec7,
}

/// One per-joint gain of [`ControllerParams`] as a host names it (the controller FMU declares
/// one parameter array per gain, `C[1]`..`C[7]`, ...): name, unit (an SI unit name, `None`
/// where the unit depends on an exponent), description and the field.
pub struct Gain {
    pub name: &'static str,
    pub unit: Option<&'static str>,
    pub description: &'static str,
    pub get: fn(&ControllerParams) -> &Vec7,
    pub get_mut: fn(&mut ControllerParams) -> &mut Vec7,
}

macro_rules! gain {
    ($name:literal, $unit:expr, $desc:literal, $field:ident) => {
        Gain { name: $name, unit: $unit, description: $desc, get: |p| &p.$field, get_mut: |p| &mut p.$field }
    };
}

/// Every per-joint gain of [`ControllerParams`].
#[rustfmt::skip]
pub const GAINS: [Gain; 26] = [
    gain!("C", Some("1/s"), "sliding surface slope C in s = de + C e (Eq. 31)", c),
    gain!("k1", None, "fast reaching law (Eq. 40) gain k1 of |s|^lambda sign(s), unit rad/s2 per (rad/s)^lambda (torque = D(q) times it); k1 > k2", k1),
    gain!("k2", None, "fast reaching law (Eq. 40) gain k2 of |s|^mu sign(s), unit rad/s2 per (rad/s)^mu", k2),
    gain!("k3", Some("1/s"), "fast reaching law (Eq. 40) linear gain k3 of s", k3),
    gain!("lambda1", Some("1"), "fast reaching law exponent lambda for |s| >= 1 (lambda1 > mu1 > 1)", lambda1),
    gain!("mu1", Some("1"), "fast reaching law exponent mu for |s| >= 1", mu1),
    gain!("lambda2", Some("1"), "fast reaching law exponent lambda for |s| < 1 (0 < lambda2 < mu2 < 1)", lambda2),
    gain!("mu2", Some("1"), "fast reaching law exponent mu for |s| < 1", mu2),
    gain!("rl_layer", Some("rad/s"), "fast reaching law linear layer for the sampled implementation (|s| below it: linear law); 0 = Eq. 40 exactly", rl_layer),
    gain!("eps", Some("rad/s2"), "sliding mode observer injection gain eps, u = -eps sign(sigma) (Eq. 34)", eps),
    gain!("eps_layer", Some("rad/s"), "observer boundary layer: sign(sigma) replaced by sat(sigma/eps_layer); 0 = pure sign", eps_layer),
    gain!("gamma", Some("s"), "observer low-pass time constant gamma of the equivalent control (Eq. 35)", gamma),
    gain!("fuzzy.width", Some("rad/s"), "width of the Gaussian fuzzy sets on the joint velocity (Eq. 39)", fuzzy_width),
    gain!("rho", Some("rad/(N.m)"), "fuzzy adaptation constant rho of d eta/dt = -s xi / rho (Eq. 37)", fuzzy_rho),
    gain!("smc_exp.k_sw", Some("rad/s2"), "smc_exp reaching law ds/dt = -k_sw sat(s/phi) - k s: switching gain k_sw", exp_k_sw),
    gain!("smc_exp.k", Some("1/s"), "smc_exp reaching law linear gain k", exp_k),
    gain!("smc_exp.phi", Some("rad/s"), "smc_exp boundary layer phi", exp_phi),
    gain!("tsmc.a", None, "tsmc_leso surface s_t = e + a sig(e)^p + b sig(de)^r: a (rad^(1-p))", tsmc_a),
    gain!("tsmc.p", Some("1"), "tsmc_leso surface exponent p (p > r)", tsmc_p),
    gain!("tsmc.b", None, "tsmc_leso surface coefficient b (rad^(1-r) s^r)", tsmc_b),
    gain!("tsmc.r", Some("1"), "tsmc_leso surface exponent r (1 < r < 2)", tsmc_r),
    gain!("tsmc.ks", Some("1/s2"), "tsmc_leso reaching v = -ks s_t - kt sig(s_t)^kappa: linear gain ks", tsmc_ks),
    gain!("tsmc.kt", None, "tsmc_leso reaching power gain kt (rad^(1-kappa)/s2)", tsmc_kt),
    gain!("tsmc.kappa", Some("1"), "tsmc_leso reaching exponent kappa (> 0)", tsmc_kappa),
    gain!("leso.omega", Some("1/s"), "linear extended state observer bandwidth omega_o, gains (3 w, 3 w^2, w^3)", leso_omega),
    gain!("tau_max", Some("N.m"), "torque limit |tau| <= tau_max, applied before the observers see the torque (default Table 2 / SPEC.md)", tau_max),
];

impl ControllerParams {
    /// Defaults for `method` (control/README.md): SPEC.md's gains; D(q_ref) (waypoint 1 for
    /// the paper's trajectory) scales the fuzzy adaptation rate per joint.
    pub fn defaults(model: &Model, q_ref: &Vec7, method: Method) -> Result<Self, ModelError> {
        if q_ref.iter().any(|x| !x.is_finite()) {
            return Err(ModelError::NonFinite { what: "q_ref" });
        }
        let d = dynamics::mass_matrix(model, q_ref).diagonal();
        if d.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(ModelError::NotPositiveDefinite);
        }
        let sets = FuzzySets::evenly_spaced(-0.5, 0.5, 0.2);
        Ok(ControllerParams {
            method,
            c: Vec7::repeat(20.0),
            k1: Vec7::repeat(5.0),
            k2: Vec7::repeat(2.0),
            k3: Vec7::repeat(20.0),
            lambda1: Vec7::repeat(1.5),
            mu1: Vec7::repeat(1.2),
            lambda2: Vec7::repeat(0.5),
            mu2: Vec7::repeat(0.8),
            rl_layer: Vec7::repeat(1e-4),
            eps: Vec7::repeat(EPS_DEFAULT),
            eps_layer: Vec7::repeat(2.0 * EPS_DEFAULT * 1e-3),
            gamma: Vec7::repeat(0.02),
            fuzzy_centres: [sets.centres; N],
            fuzzy_width: Vec7::repeat(sets.width),
            fuzzy_rho: d.map(|x| 5e-4 / x),
            exp_k_sw: Vec7::repeat(5.0),
            exp_k: Vec7::repeat(20.0),
            exp_phi: Vec7::repeat(0.5),
            tsmc_a: Vec7::repeat(1.0),
            tsmc_p: Vec7::repeat(2.0),
            tsmc_b: Vec7::repeat(0.133),
            tsmc_r: Vec7::repeat(1.25),
            tsmc_ks: Vec7::repeat(400.0),
            tsmc_kt: Vec7::repeat(20.0),
            tsmc_kappa: Vec7::repeat(0.5),
            leso_omega: Vec7::repeat(100.0),
            leso_substeps: 10,
            tau_max: model.limits.tau_max,
        })
    }

    /// Defaults for the paper's arm and trajectory (D at waypoint 1).
    pub fn paper(method: Method) -> Result<Self, ModelError> {
        let model = Model::paper();
        let q1 = hydroarm_model::params::paper_waypoints()[0];
        Self::defaults(&model, &q1, method)
    }

    /// Fuzzy sets of joint i.
    pub fn fuzzy_sets(&self) -> [FuzzySets; N] {
        core::array::from_fn(|i| FuzzySets { centres: self.fuzzy_centres[i], width: self.fuzzy_width[i] })
    }

    /// Gains of the fast reaching law (Eq. 40) of joint i.
    pub fn fast_reaching_gains(&self, i: usize) -> FastReachingGains {
        FastReachingGains {
            k1: self.k1[i],
            k2: self.k2[i],
            k3: self.k3[i],
            lambda1: self.lambda1[i],
            mu1: self.mu1[i],
            lambda2: self.lambda2[i],
            mu2: self.mu2[i],
            layer: self.rl_layer[i],
        }
    }

    /// Gains of the terminal sliding mode law of joint i (method `tsmc_leso`).
    pub fn tsmc_gains(&self, i: usize) -> TsmcGains {
        TsmcGains {
            a: self.tsmc_a[i],
            p: self.tsmc_p[i],
            b: self.tsmc_b[i],
            r: self.tsmc_r[i],
            ks: self.tsmc_ks[i],
            kt: self.tsmc_kt[i],
            kappa: self.tsmc_kappa[i],
        }
    }

    /// Check every constraint stated in the field docs (finite, signs, exponent orderings).
    pub fn validate(&self) -> Result<(), ModelError> {
        let all: [(&str, &Vec7); 26] = [
            ("rl_layer", &self.rl_layer),
            ("eps_layer", &self.eps_layer),
            ("c", &self.c),
            ("k1", &self.k1),
            ("k2", &self.k2),
            ("k3", &self.k3),
            ("lambda1", &self.lambda1),
            ("mu1", &self.mu1),
            ("lambda2", &self.lambda2),
            ("mu2", &self.mu2),
            ("eps", &self.eps),
            ("gamma", &self.gamma),
            ("fuzzy_width", &self.fuzzy_width),
            ("fuzzy_rho", &self.fuzzy_rho),
            ("exp_k_sw", &self.exp_k_sw),
            ("exp_k", &self.exp_k),
            ("exp_phi", &self.exp_phi),
            ("tsmc_a", &self.tsmc_a),
            ("tsmc_p", &self.tsmc_p),
            ("tsmc_b", &self.tsmc_b),
            ("tsmc_r", &self.tsmc_r),
            ("tsmc_ks", &self.tsmc_ks),
            ("tsmc_kt", &self.tsmc_kt),
            ("tsmc_kappa", &self.tsmc_kappa),
            ("leso_omega", &self.leso_omega),
            ("tau_max", &self.tau_max),
        ];
        let bad =
            |name: &str, i: usize, why: &str| Err(ModelError::InvalidParameter(format!("{name}[{}] {why}", i + 1)));
        for (name, v) in all.iter() {
            for i in 0..N {
                if !v[i].is_finite() {
                    return bad(name, i, "is not finite");
                }
                if v[i] < 0.0 {
                    return bad(name, i, "must be >= 0");
                }
            }
        }
        for i in 0..N {
            let pos: [(&str, f64); 12] = [
                ("gamma", self.gamma[i]),
                ("fuzzy_width", self.fuzzy_width[i]),
                ("fuzzy_rho", self.fuzzy_rho[i]),
                ("exp_phi", self.exp_phi[i]),
                ("tsmc_b", self.tsmc_b[i]),
                ("leso_omega", self.leso_omega[i]),
                ("tau_max", self.tau_max[i]),
                ("lambda2", self.lambda2[i]),
                ("mu2", self.mu2[i]),
                ("tsmc_kappa", self.tsmc_kappa[i]),
                ("tsmc_r", self.tsmc_r[i]),
                ("tsmc_p", self.tsmc_p[i]),
            ];
            for (name, x) in pos {
                if x <= 0.0 {
                    return bad(name, i, "must be > 0");
                }
            }
            if !(self.lambda1[i] > self.mu1[i] && self.mu1[i] > 1.0) {
                return bad("lambda1/mu1", i, "must satisfy lambda1 > mu1 > 1");
            }
            if !(self.lambda2[i] < self.mu2[i] && self.mu2[i] < 1.0) {
                return bad("lambda2/mu2", i, "must satisfy 0 < lambda2 < mu2 < 1");
            }
            if !(self.tsmc_r[i] > 1.0 && self.tsmc_r[i] < 2.0 && self.tsmc_p[i] > self.tsmc_r[i]) {
                return bad("tsmc_r/tsmc_p", i, "must satisfy 1 < r < 2 and p > r");
            }
            if self.fuzzy_centres[i].iter().any(|c| !c.is_finite()) {
                return bad("fuzzy_centres", i, "is not finite");
            }
        }
        if self.leso_substeps == 0 || self.leso_substeps > 10_000 {
            return Err(ModelError::InvalidParameter(format!(
                "leso_substeps must be in 1..=10000, got {}",
                self.leso_substeps
            )));
        }
        Ok(())
    }
}
