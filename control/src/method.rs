//! The control methods compared in Sec. 5.3, with stable integer codes (the FMU's enumeration
//! values) and stable names.

use hydroarm_model::ModelError;

/// Which control law the [`crate::Controller`] applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Proposed: sliding mode disturbance observer + adaptive fuzzy estimator of the observer
    /// residual + fast reaching law (Eqs. 31-41). Code 1, name "afsmc".
    Afsmc,
    /// Ablation of Fig. 13: `Afsmc` without the fuzzy term. Code 2, name "afsmc_nofuzzy".
    AfsmcNoFuzzy,
    /// Traditional SMC: same observer, exponential reaching law with saturation, no fuzzy.
    /// Code 3, name "smc_exp".
    SmcExp,
    /// Existing method \[9\]: nonsingular fast terminal sliding mode + linear extended state
    /// observer (see [`crate::tsmc_leso`]). Code 4, name "tsmc_leso".
    TsmcLeso,
}

impl Method {
    /// Every method, in code order.
    pub const ALL: [Method; 4] = [Method::Afsmc, Method::AfsmcNoFuzzy, Method::SmcExp, Method::TsmcLeso];

    /// Stable integer code 1..=4 (FMI enumeration value).
    pub fn code(self) -> i32 {
        match self {
            Method::Afsmc => 1,
            Method::AfsmcNoFuzzy => 2,
            Method::SmcExp => 3,
            Method::TsmcLeso => 4,
        }
    }

    /// Method from its integer code; error for anything but 1..=4.
    pub fn from_code(code: i32) -> Result<Self, ModelError> {
        Method::ALL
            .iter()
            .copied()
            .find(|m| m.code() == code)
            .ok_or_else(|| ModelError::InvalidParameter(format!("method code must be 1..=4, got {code}")))
    }

    /// Stable name ("afsmc", "afsmc_nofuzzy", "smc_exp", "tsmc_leso").
    pub fn name(self) -> &'static str {
        match self {
            Method::Afsmc => "afsmc",
            Method::AfsmcNoFuzzy => "afsmc_nofuzzy",
            Method::SmcExp => "smc_exp",
            Method::TsmcLeso => "tsmc_leso",
        }
    }

    /// Method from its name; error for an unknown name.
    pub fn from_name(name: &str) -> Result<Self, ModelError> {
        Method::ALL
            .iter()
            .copied()
            .find(|m| m.name() == name)
            .ok_or_else(|| ModelError::InvalidParameter(format!("unknown method name {name:?}")))
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_and_names_round_trip() {
        for (k, m) in Method::ALL.iter().enumerate() {
            assert_eq!(m.code(), k as i32 + 1);
            assert_eq!(Method::from_code(m.code()).unwrap(), *m);
            assert_eq!(Method::from_name(m.name()).unwrap(), *m);
        }
        assert_eq!(Method::Afsmc.name(), "afsmc");
        assert_eq!(Method::AfsmcNoFuzzy.name(), "afsmc_nofuzzy");
        assert_eq!(Method::SmcExp.name(), "smc_exp");
        assert_eq!(Method::TsmcLeso.name(), "tsmc_leso");
        assert!(Method::from_code(0).is_err() && Method::from_code(5).is_err());
        assert!(Method::from_name("pid").is_err());
    }
}
