//! The distributions of a swept field, and drawing from them.

use rand::{Rng, RngExt};
use serde::Deserialize;
use toml::Value;

/// A normal distribution, optionally truncated to `[low, high]` (drawn again until inside).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalSpec {
    /// Mean.
    pub mean: f64,
    /// Standard deviation (> 0).
    pub std: f64,
    /// Lower bound (none: unbounded).
    #[serde(default)]
    pub low: Option<f64>,
    /// Upper bound (none: unbounded).
    #[serde(default)]
    pub high: Option<f64>,
}

/// Evenly spaced grid values `low, …, high` (`count` of them).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First value.
    pub low: f64,
    /// Last value.
    pub high: f64,
    /// Number of values (≥ 2, or 1 for `low` alone).
    pub count: usize,
}

/// Grid values: listed, or evenly spaced.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum GridSpec {
    /// The values as listed (numbers, strings, tables: anything the field takes).
    Values(Vec<Value>),
    /// `count` evenly spaced numbers from `low` to `high`.
    Range(RangeSpec),
}

/// How one field varies over the runs.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// Uniform on `[low, high]`.
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Normal, optionally truncated.
    Normal(NormalSpec),
    /// `exp` of a uniform on `[ln low, ln high]` (`0 < low < high`).
    LogUniform {
        /// Lower end (> 0).
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// One of the values, each with the same probability.
    Choice(Vec<Value>),
    /// Every value, in every combination with the other grids (full factorial).
    Grid(Vec<Value>),
}

/// Attempts of a truncated normal before the bounds are declared too far in the tail.
const NORMAL_ATTEMPTS: usize = 10_000;

impl Dist {
    /// Every problem with the parameters of the distribution (ranges empty or reversed,
    /// non-finite numbers, a non-positive log-uniform end, no values).
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        let finite = |p: &mut Vec<String>, name: &str, v: f64| {
            if !v.is_finite() {
                p.push(format!("{name} = {v} must be a finite number"));
            }
        };
        match self {
            Dist::Uniform { low, high } | Dist::LogUniform { low, high } => {
                finite(&mut p, "low", *low);
                finite(&mut p, "high", *high);
                if !(low < high) {
                    p.push(format!("needs low < high, got [{low}, {high}]"));
                }
                if matches!(self, Dist::LogUniform { .. }) && !(*low > 0.0) {
                    p.push(format!("log-uniform needs 0 < low, got low = {low}"));
                }
            }
            Dist::Normal(n) => {
                finite(&mut p, "mean", n.mean);
                if !(n.std > 0.0 && n.std.is_finite()) {
                    p.push(format!("std = {} must be a positive finite number", n.std));
                }
                for (name, b) in [("low", n.low), ("high", n.high)] {
                    if let Some(b) = b {
                        finite(&mut p, name, b);
                    }
                }
                if let (Some(lo), Some(hi)) = (n.low, n.high)
                    && !(lo < hi)
                {
                    p.push(format!("needs low < high, got [{lo}, {hi}]"));
                }
            }
            Dist::Choice(v) | Dist::Grid(v) => {
                if v.is_empty() {
                    p.push("needs at least one value".into());
                }
                for (k, x) in v.iter().enumerate() {
                    if let Value::Float(f) = x
                        && !f.is_finite()
                    {
                        p.push(format!("value [{k}] = {f} must be finite"));
                    }
                }
            }
        }
        p
    }

    /// The values the distribution can reach at its extremes (bounds, or every listed value):
    /// where a study is checked before any sample is drawn.
    pub fn probes(&self) -> Vec<Value> {
        match self {
            Dist::Uniform { low, high } | Dist::LogUniform { low, high } => {
                vec![Value::Float(*low), Value::Float(*high)]
            }
            Dist::Normal(n) => [n.low, n.high]
                .into_iter()
                .flatten()
                .map(Value::Float)
                .collect(),
            Dist::Choice(v) | Dist::Grid(v) => v.clone(),
        }
    }

    /// Whether every value is a number (the column is numeric).
    pub fn numeric(&self) -> bool {
        match self {
            Dist::Choice(v) | Dist::Grid(v) => v
                .iter()
                .all(|x| matches!(x, Value::Float(_) | Value::Integer(_))),
            _ => true,
        }
    }

    /// One draw (a grid is not drawn: its value comes from the run's grid cell).
    ///
    /// # Errors
    /// A truncated normal whose bounds no draw reached in 10 000 attempts.
    pub fn draw<R: Rng>(&self, rng: &mut R) -> Result<Value, String> {
        Ok(match self {
            Dist::Uniform { low, high } => Value::Float(low + (high - low) * unit(rng)),
            Dist::LogUniform { low, high } => {
                let (a, b) = (low.ln(), high.ln());
                Value::Float((a + (b - a) * unit(rng)).exp().clamp(*low, *high))
            }
            Dist::Normal(n) => {
                for _ in 0..NORMAL_ATTEMPTS {
                    let x = n.mean + n.std * standard_normal(rng);
                    if n.low.is_none_or(|lo| x >= lo) && n.high.is_none_or(|hi| x <= hi) {
                        return Ok(Value::Float(x));
                    }
                }
                return Err(format!(
                    "normal(mean {}, std {}) truncated to [{:?}, {:?}]: no draw fell inside in {NORMAL_ATTEMPTS} attempts; widen the bounds",
                    n.mean, n.std, n.low, n.high
                ));
            }
            Dist::Choice(v) => v[rng.random_range(0..v.len())].clone(),
            Dist::Grid(_) => unreachable!("grid values come from the cell"),
        })
    }
}

/// Uniform on `[0, 1)` from the top 53 bits of one 64-bit draw.
fn unit<R: Rng>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw (Box–Muller, the cosine branch; two uniform draws).
fn standard_normal<R: Rng>(rng: &mut R) -> f64 {
    let u1 = 1.0 - unit(rng); // (0, 1]: the logarithm is finite
    let u2 = unit(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// `v` rounded to 12 significant digits: the grid value 0.225, not 0.22499999999999998.
fn decimal(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

/// The values of a grid.
pub(crate) fn grid_values(g: &GridSpec) -> Vec<Value> {
    match g {
        GridSpec::Values(v) => v.clone(),
        GridSpec::Range(r) if r.count == 1 => vec![Value::Float(r.low)],
        GridSpec::Range(r) => (0..r.count)
            .map(|k| {
                let s = k as f64 / (r.count - 1) as f64;
                Value::Float(if k + 1 == r.count {
                    r.high
                } else {
                    decimal(r.low + s * (r.high - r.low))
                })
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn draws_stay_in_their_ranges_and_normal_has_its_moments() {
        let mut r = ChaCha8Rng::seed_from_u64(3);
        let n = Dist::Normal(NormalSpec {
            mean: 1.0,
            std: 0.5,
            low: None,
            high: None,
        });
        let xs: Vec<f64> = (0..20_000)
            .map(|_| n.draw(&mut r).unwrap().as_float().unwrap())
            .collect();
        let m = xs.iter().sum::<f64>() / xs.len() as f64;
        let s = (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / xs.len() as f64).sqrt();
        assert!((m - 1.0).abs() < 0.02 && (s - 0.5).abs() < 0.02, "{m} {s}");
        let lu = Dist::LogUniform {
            low: 1e-3,
            high: 1e-1,
        };
        let below_1e2 = (0..10_000)
            .map(|_| lu.draw(&mut r).unwrap().as_float().unwrap())
            .inspect(|x| assert!((1e-3..=1e-1).contains(x)))
            .filter(|x| *x < 1e-2)
            .count();
        // Half the draws lie in each decade.
        assert!((4700..5300).contains(&below_1e2), "{below_1e2}");
        let t = Dist::Normal(NormalSpec {
            mean: 0.0,
            std: 1.0,
            low: Some(0.5),
            high: Some(0.6),
        });
        for _ in 0..100 {
            let x = t.draw(&mut r).unwrap().as_float().unwrap();
            assert!((0.5..=0.6).contains(&x));
        }
        let far = Dist::Normal(NormalSpec {
            mean: 0.0,
            std: 1.0,
            low: Some(40.0),
            high: None,
        });
        assert!(far.draw(&mut r).unwrap_err().contains("widen the bounds"));
    }

    #[test]
    fn bad_parameters_are_named() {
        let p = Dist::LogUniform {
            low: -1.0,
            high: 1.0,
        }
        .problems();
        assert!(p.iter().any(|m| m.contains("0 < low")), "{p:?}");
        let p = Dist::Uniform {
            low: 2.0,
            high: 1.0,
        }
        .problems();
        assert!(p.iter().any(|m| m.contains("low < high")), "{p:?}");
        assert!(!Dist::Choice(vec![]).problems().is_empty());
        let g = grid_values(&GridSpec::Range(RangeSpec {
            low: 0.1,
            high: 2.0,
            count: 20,
        }));
        assert_eq!(g.len(), 20);
        assert_eq!(g[19], Value::Float(2.0));
        assert_eq!(g[5], Value::Float(0.6));
    }
}
