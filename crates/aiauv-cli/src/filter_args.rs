//! The flags of the safety filter and the other avoidance methods, shared by `compare` and
//! `scene`, and the parser of a method's name.

use anyhow::Result;

/// `(flag, value)` pairs as command-line words: `--flag value …`.
pub(crate) fn flag_words<'a>(pairs: impl IntoIterator<Item = (&'a str, String)>) -> Vec<String> {
    pairs
        .into_iter()
        .flat_map(|(flag, v)| [flag.to_string(), v])
        .collect()
}

/// The safety filter of `compare`'s filtered methods (and of the scene `aiauv scene` prints).
#[derive(clap::Args, Debug, Clone)]
pub(crate) struct FilterArgs {
    /// The filter's α₁ = α₂ (1/s).
    #[arg(long, default_value_t = aiauv_control::FilterConfig::DEFAULT_ALPHA[0])]
    pub alpha: f64,
    /// The clearance (m) the filter keeps.
    #[arg(long, default_value_t = aiauv_control::FilterConfig::DEFAULT_CLEARANCE)]
    pub clearance: f64,
    /// The filter's bound w̄ on the model mismatch (rad/s², every joint).
    #[arg(long, default_value_t = 0.0)]
    pub w_bar: f64,
    /// The robust methods' range μ₋,μ₊ of the true inertia over the controller's estimate
    /// (the scenes' estimate M̂ = 0.5 M is μ = 2).
    #[arg(long, value_delimiter = ',', default_values_t = [1.5, 2.5])]
    pub inertia_range: Vec<f64>,
    /// The robust methods' range δ₋,δ₊ of the true drag over the estimate (D̂ = 0.5 D: δ = 2).
    #[arg(long, value_delimiter = ',', default_values_t = [1.5, 2.5])]
    pub drag_range: Vec<f64>,
    /// The robust methods' braking rows: the fraction of each row's braking capacity whose
    /// braking distance it keeps (0: none).
    #[arg(long, default_value_t = 0.5)]
    pub braking: f64,
    /// The observer method's gain K (1/s) of its disturbance observer (robust-observer-thrusters).
    #[arg(long, default_value_t = aiauv_study::compare::DEFAULT_OBSERVER_GAIN)]
    pub observer_gain: f64,
    /// The observer method's bound ρ on the rate of change of the acceleration error
    /// ((m/s², rad/s²) per s).
    #[arg(long, default_value_t = aiauv_study::compare::DEFAULT_OBSERVER_RATE)]
    pub observer_rate: f64,
    /// The potential-field method's gain η (rad/s² · m³).
    #[arg(long, default_value_t = aiauv_study::compare::DEFAULT_APF_GAIN)]
    pub apf_gain: f64,
    /// The potential-field method's influence distance ρ₀ (m, from the clearance kept).
    #[arg(long, default_value_t = aiauv_study::compare::DEFAULT_APF_RANGE)]
    pub apf_range: f64,
    /// The MPC method's horizon N (steps).
    #[arg(long, default_value_t = aiauv_study::compare::DEFAULT_MPC_HORIZON)]
    pub mpc_horizon: usize,
    /// The MPC method's step Δt (s).
    #[arg(long, default_value_t = aiauv_study::compare::DEFAULT_MPC_DT)]
    pub mpc_dt: f64,
    /// The MPC method's discount γ of later input changes (in (0, 1]).
    #[arg(long, default_value_t = aiauv_study::compare::DEFAULT_MPC_DISCOUNT)]
    pub mpc_discount: f64,
    /// The MPC method's screening distance (m): obstacle rows below this nominal margin.
    #[arg(long, default_value_t = 0.2)]
    pub mpc_range: f64,
}

impl FilterArgs {
    /// The potential field these flags describe (checked when the scenes are prepared).
    pub(crate) fn potential(&self) -> aiauv_sim::PotentialSpec {
        aiauv_sim::PotentialSpec {
            gain: self.apf_gain,
            range: self.apf_range,
            clearance: 0.0,
        }
    }

    /// The MPC these flags describe (checked when the scenes are prepared).
    pub(crate) fn mpc(&self) -> aiauv_sim::MpcSpec {
        aiauv_sim::MpcSpec {
            discount: self.mpc_discount,
            range: self.mpc_range,
            ..aiauv_sim::MpcSpec::new(self.mpc_horizon, self.mpc_dt)
        }
    }

    /// These flags as command-line words that parse back to the same values (every flag given:
    /// the numbers in their shortest form that reads back to the same `f64`).
    pub(crate) fn words(&self) -> Vec<String> {
        let pair = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
        flag_words([
            ("--alpha", self.alpha.to_string()),
            ("--clearance", self.clearance.to_string()),
            ("--w-bar", self.w_bar.to_string()),
            ("--inertia-range", pair(&self.inertia_range)),
            ("--drag-range", pair(&self.drag_range)),
            ("--braking", self.braking.to_string()),
            ("--observer-gain", self.observer_gain.to_string()),
            ("--observer-rate", self.observer_rate.to_string()),
            ("--apf-gain", self.apf_gain.to_string()),
            ("--apf-range", self.apf_range.to_string()),
            ("--mpc-horizon", self.mpc_horizon.to_string()),
            ("--mpc-dt", self.mpc_dt.to_string()),
            ("--mpc-discount", self.mpc_discount.to_string()),
            ("--mpc-range", self.mpc_range.to_string()),
        ])
    }

    /// The filter these flags describe.
    ///
    /// # Errors
    /// A range that is not two numbers, naming the flag.
    pub(crate) fn spec(&self) -> Result<aiauv_sim::FilterSpec> {
        for (flag, v) in [
            ("--inertia-range", &self.inertia_range),
            ("--drag-range", &self.drag_range),
        ] {
            anyhow::ensure!(
                v.len() == 2,
                "{flag} takes two numbers, low and high, as in {flag} 1.5,2.5 (got {})",
                v.len()
            );
        }
        Ok(aiauv_sim::FilterSpec {
            alpha: [self.alpha, self.alpha],
            clearance: self.clearance,
            w_bar: aiauv_sim::PerJoint::Scalar(self.w_bar),
            uncertainty: aiauv_sim::UncertaintySpec {
                inertia: [self.inertia_range[0], self.inertia_range[1]],
                drag: [self.drag_range[0], self.drag_range[1]],
                thrust: 0.0,
            },
            braking: (self.braking > 0.0).then_some(self.braking),
            observer: Some(aiauv_sim::ObserverSpec {
                gain: self.observer_gain,
                rate_bound: self.observer_rate,
            }),
            ..aiauv_sim::FilterSpec::default()
        })
    }
}

/// A method of `compare` by its table name (`--method`, `--methods`): clap lists
/// [`AvoidMethod::ALL`](aiauv_study::compare::AvoidMethod::ALL) in the help and in the error of a
/// name that is none of them.
pub(crate) fn avoid_method()
-> impl clap::builder::TypedValueParser<Value = aiauv_study::compare::AvoidMethod> {
    use aiauv_study::compare::AvoidMethod;
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(AvoidMethod::ALL.map(AvoidMethod::name))
        .try_map(|name| AvoidMethod::from_name(&name).ok_or(format!("no method {name:?}")))
}
