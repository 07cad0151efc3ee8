//! Simulated sensors: the truth plus seeded, white Gaussian noise, at each sensor's rate.
//!
//! Inputs (DVL `u`, `v`, `w`; compass/IMU `q`, `r`, `phi`, `theta`) are read at every prediction step with
//! the configured standard deviations. Measurements (position, depth, heading) are produced
//! when due: sensor `s` samples at `n / rate_hz`, `n = 0, 1, ...`, and a sample falling between
//! two calls is delivered (with the truth of the later call) at the next call. A noise scale
//! multiplies every *measurement* standard deviation (the thesis' tenfold noise jump, Figs 6.5
//! and 6.9, is scale 10); input noise is unaffected. Gaussian samples come from the
//! Box-Muller transform over a ChaCha8 stream, so a seed fixes every reading.

use super::ekf::{Measurement, Sensor};
use super::model::Inputs;
use super::{NavConfig, NavError};
use crate::input::Validate;
use crate::vehicle::kinematics::wrap_pi;
use nalgebra::Vector6;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One standard normal sample (Box-Muller).
pub fn standard_normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The simulated sensor suite of Sec 6.1.
#[derive(Debug, Clone)]
pub struct SensorSuite {
    cfg: NavConfig,
    rng: ChaCha8Rng,
    scale: f64,
    next: [u64; 3],
}

impl SensorSuite {
    /// Sensors with the noises and rates of `cfg` (validated) and random stream `seed`.
    pub fn new(cfg: &NavConfig, seed: u64) -> Result<Self, NavError> {
        cfg.validate()?;
        Ok(Self {
            cfg: *cfg,
            rng: ChaCha8Rng::seed_from_u64(seed),
            scale: 1.0,
            next: [0; 3],
        })
    }

    /// Multiply every measurement noise standard deviation by `scale` from now on (1 = nominal).
    pub fn set_measurement_noise_scale(&mut self, scale: f64) {
        self.scale = scale;
    }

    /// Noisy inputs from the true `eta = [x y z phi theta psi]` and `nu = [u v w p q r]`.
    pub fn inputs(&mut self, eta: &Vector6<f64>, nu: &Vector6<f64>) -> Inputs {
        let s = self.cfg.dvl.std_mps;
        let sr = self.cfg.imu.rate_std_deg_s.to_radians();
        let sa = self.cfg.imu.attitude_std_deg.to_radians();
        let rng = &mut self.rng;
        Inputs {
            u: nu[0] + s * standard_normal(rng),
            v: nu[1] + s * standard_normal(rng),
            w: nu[2] + s * standard_normal(rng),
            q: nu[4] + sr * standard_normal(rng),
            r: nu[5] + sr * standard_normal(rng),
            phi: eta[3] + sa * standard_normal(rng),
            theta: eta[4] + sa * standard_normal(rng),
        }
    }

    /// The measurements due at time `t` (s) of the true `eta`, in the order position, depth,
    /// heading.
    pub fn measurements(&mut self, t: f64, eta: &Vector6<f64>) -> [Option<Measurement>; 3] {
        let rates = [
            self.cfg.position.rate_hz,
            self.cfg.depth.rate_hz,
            self.cfg.heading.rate_hz,
        ];
        let mut out = [None; 3];
        for (i, sensor) in Sensor::ALL.iter().enumerate() {
            // Due when t >= n / rate (with a tolerance for accumulated time steps).
            let last_due = (t * rates[i] + 1e-6).floor();
            if last_due < 0.0 || (last_due as u64) < self.next[i] {
                continue;
            }
            self.next[i] = last_due as u64 + 1;
            let rng = &mut self.rng;
            let k = self.scale;
            out[i] = Some(match sensor {
                Sensor::Position => {
                    let s = k * self.cfg.position.std_m;
                    Measurement::Position {
                        x: eta[0] + s * standard_normal(rng),
                        y: eta[1] + s * standard_normal(rng),
                    }
                }
                Sensor::Depth => Measurement::Depth {
                    z: eta[2] + k * self.cfg.depth.std_m * standard_normal(rng),
                },
                Sensor::Heading => Measurement::Heading {
                    psi: wrap_pi(eta[5] + k * self.cfg.heading_std() * standard_normal(rng)),
                },
            });
        }
        out
    }
}
