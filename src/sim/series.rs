//! Time series of simulated states.

use super::{Simulator, State};
use crate::vehicle::thrusters::Thrusts;
use crate::vehicle::Plant;
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

/// One recorded instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// `eta = [x y z phi theta psi]`.
    pub eta: [f64; 6],
    /// `nu = [u v w p q r]`.
    pub nu: [f64; 6],
    /// Actual thrusts (N), one per thruster of the layout.
    pub thrust: Thrusts,
    /// Power (W).
    pub power: f64,
    /// Energy so far (J).
    pub energy: f64,
}

impl Sample {
    /// Record `state` of `sim`.
    pub fn of<P: Plant>(sim: &Simulator<P>, state: &State) -> Self {
        Self {
            t: state.t,
            eta: vec6(&state.eta),
            nu: vec6(&state.nu),
            thrust: sim.thrusts_of(state),
            power: sim.power(state),
            energy: state.energy,
        }
    }
}

fn vec6(v: &Vector6<f64>) -> [f64; 6] {
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// A recorded run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TimeSeries {
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

impl TimeSeries {
    /// An empty series with room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            samples: Vec::with_capacity(n),
        }
    }

    /// Append a sample.
    pub fn push(&mut self, s: Sample) {
        self.samples.push(s);
    }

    /// The last sample.
    pub fn last(&self) -> Option<&Sample> {
        self.samples.last()
    }

    /// Maximum of `f` over the samples (NaN-free inputs assumed).
    pub fn max_of(&self, f: impl Fn(&Sample) -> f64) -> f64 {
        self.samples.iter().map(f).fold(f64::NEG_INFINITY, f64::max)
    }

    /// Write the series as CSV: `t,x,y,z,phi,theta,psi,u,v,w,p,q,r,T1,..,Tn,power,energy` (one
    /// column per thruster: `T1..T4` on the DST-R-100-4).
    pub fn write_csv(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        let n = self.samples.first().map_or(0, |s| s.thrust.len());
        let thrusts: String = (1..=n).map(|i| format!("T{i},")).collect();
        writeln!(
            out,
            "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,{thrusts}power,energy"
        )?;
        for s in &self.samples {
            write!(out, "{}", s.t)?;
            for v in s.eta.iter().chain(&s.nu).chain(&s.thrust) {
                write!(out, ",{v}")?;
            }
            writeln!(out, ",{},{}", s.power, s.energy)?;
        }
        Ok(())
    }
}
