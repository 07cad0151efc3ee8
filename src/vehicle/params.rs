//! Vehicle parameters of the DST-R-100-4 and their validation.
//!
//! One serde type, [`VehicleParams`], holds every coefficient of the model. The preset
//! [`VehicleParams::dst_r100_4`] is the vehicle of the thesis; `docs/parameters.md` lists every
//! coefficient with its value and origin (thesis table/equation, derived from which thesis result,
//! or assumed and why; docs/decisions.md, D1). The derivations that the code performs are in
//! [`derived`].
//!
//! ## Buoyancy (docs/decisions.md, D2)
//!
//! The thesis prints W = 152.055 N and B = 192.5703 N (Eq 2.37-2.38), i.e. 40.5 N of net
//! buoyancy, while the vertical thruster gives at most 22 N: as printed the vehicle could never
//! dive, contradicting the depth results of Sec 4.4.3, and the LTI model (Eq 2.50) has no heave
//! restoring term at all, i.e. it assumes neutral trim. The real vehicle is ballasted. The trim
//! is therefore explicit: `net_buoyancy = B - W` in newtons, and the preset is **neutral**
//! (`net_buoyancy = 0`), which is what Eq 2.50 and the reported w_max = 0.5 m/s (Eq 4.15) imply.
//! [`VehicleParams::dst_r100_4_as_printed`] keeps the printed B; a test shows that with it a
//! full 22 N downward thrust still makes the vehicle rise.
//!
//! ## Thruster yaw sign (Eq 4.12 vs Eq 4.14; docs/decisions.md, D14)
//!
//! Eq 4.12 gives `N = d T1 - d T2 + h T3`, Eq 4.14 prints the opposite sign for T1 and T2. The
//! force-distribution text (Sec 4.4.1: to turn clockwise, i.e. positive yaw rate in NED,
//! `T1 > T2`, Eq 4.17) agrees with Eq 4.12, so T1 is the port thruster, T2 the starboard one,
//! and we use Eq 4.12.

use super::kinematics::skew;
use super::limits::{R_MAX, U_MAX};
use super::thrusters::ThrusterLayout;
use crate::input::{InputError, Validate};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Hydrodynamic added mass, SNAME derivatives (negative numbers), Table 3.5 and Eq 2.39.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AddedMass {
    /// Diagonal `[X_udot, Y_vdot, Z_wdot, K_pdot, M_qdot, N_rdot]` (kg, kg m^2/rad).
    pub diagonal: [f64; 6],
    /// `Y_rdot`, sway-yaw coupling of Eq 2.39 (kg m/rad).
    pub y_rdot: f64,
    /// `Z_qdot`, heave-pitch coupling of Eq 2.39 (kg m/rad).
    pub z_qdot: f64,
    /// Keep the added-mass Coriolis terms that couple surge/sway/heave into pitch and yaw (the
    /// Munk moments). `false` cancels them as Fossen's PythonVehicleSimulator does for the
    /// REMUS 100; see [`crate::vehicle::dynamics`] for why that is the default here.
    pub munk_moments: bool,
}

/// Hydrodynamic damping, SNAME derivatives (non-positive numbers), Eq 2.40 and 2.49.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// Linear `[X_u, Y_v, Z_w, K_p, M_q, N_r]` of the nonlinear model (Case 1).
    pub linear: [f64; 6],
    /// Quadratic `[X_|u|u, Y_|v|v, Z_|w|w, K_|p|p, M_|q|q, N_|r|r]` of the nonlinear model.
    pub quadratic: [f64; 6],
    /// Linear `[X_u, Y_v, Z_w, K_p, M_q, N_r]` of the LTI model (Case 2, Eq 2.49).
    pub lti: [f64; 6],
    /// Linear coupling `[Y_r, N_v, Z_q, M_w]` of Eq 2.40 / 2.49.
    pub coupling: [f64; 4],
}

/// Every coefficient of the DST-R-100-4 model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// A name for the parameter set.
    pub name: String,
    /// Mass in air `m` (kg), Sec 2.5.1.
    pub mass: f64,
    /// Gravitational acceleration `g` (m/s^2); 9.81 reproduces W of Eq 2.37.
    pub gravity: f64,
    /// Water density `rho` (kg/m^3).
    pub rho: f64,
    /// Inertia tensor about CO `[[Ix, -Ixy, -Ixz], ...]` (kg m^2), Eq 2.36.
    pub inertia: [[f64; 3]; 3],
    /// Centre of gravity `r_G` in body axes (m), Sec 2.5.1.
    pub r_g: [f64; 3],
    /// Centre of buoyancy `r_B` in body axes (m), Sec 2.5.1.
    pub r_b: [f64; 3],
    /// Net buoyancy `B - W` (N); positive floats up. See the module docs.
    pub net_buoyancy: f64,
    /// Added mass, Table 3.5.
    pub added_mass: AddedMass,
    /// Damping, Tables 3.1-3.3 and the derived rotational terms.
    pub damping: Damping,
    /// Thrusters: their layout, limits, response and power (Sec 4.2-4.3, Eq 4.12,
    /// Eq 5.9-5.10; [`super::thrusters`]).
    pub thrusters: ThrusterLayout,
}

/// Derivations of coefficients the thesis does not print, from results it does print.
pub mod derived {
    /// Full yaw moment of the two forward thrusters, `2 * T_max * d` (N m), Sec 4.3 test case 4.
    pub fn full_yaw_moment(t_max: f64, d: f64) -> f64 {
        2.0 * t_max * d
    }

    /// LTI yaw damping `N_r` such that the full yaw moment gives `r_max` (Eq 4.15):
    /// steady state of Eq 2.45 in yaw, `N_r r_max + N = 0`.
    pub fn lti_yaw_damping(t_max: f64, d: f64, r_max: f64) -> f64 {
        -full_yaw_moment(t_max, d) / r_max
    }

    /// Share of the quadratic term in the total surge drag at `u_max` for the nonlinear model
    /// (Table 3.1, Case 1): `X_|u|u u^2 / (X_|u|u u^2 + X_u u)`.
    pub fn quadratic_share(x_u: f64, x_uu: f64, u_max: f64) -> f64 {
        let quad = x_uu * u_max * u_max;
        quad / (quad + x_u * u_max)
    }

    /// Split a linear damping `n_lti` (valid at speed `s_max`) into linear and quadratic parts
    /// with the given quadratic share, keeping the same total force at `s_max`.
    pub fn split_damping(n_lti: f64, share: f64, s_max: f64) -> (f64, f64) {
        ((1.0 - share) * n_lti, share * n_lti / s_max)
    }

    /// Linear roll or pitch damping for a chosen relative damping ratio `zeta` of the
    /// restoring oscillation, `-2 zeta omega_n (I - I_dot)` with `omega_n = sqrt(W BG / (I - I_dot))`
    /// (the rule Fossen's PythonVehicleSimulator uses for the REMUS 100 roll and pitch).
    pub fn rotational_damping(zeta: f64, inertia_total: f64, restoring: f64) -> f64 {
        let omega_n = (restoring / inertia_total).sqrt();
        -2.0 * zeta * omega_n * inertia_total
    }

    /// Power coefficient of Eq 5.9 (Appendix B, Eq B.14): `2 pi K_Q / (sqrt(rho) D |K_T|^1.5)`.
    pub fn power_coefficient(k_q: f64, k_t: f64, rho: f64, diameter: f64) -> f64 {
        2.0 * std::f64::consts::PI * k_q / (rho.sqrt() * diameter * k_t.abs().powf(1.5))
    }
}

/// Relative damping ratio assumed for roll (PythonVehicleSimulator `remus100.py`, `zeta_roll`).
pub const ZETA_ROLL: f64 = 0.3;
/// Relative damping ratio assumed for pitch (PythonVehicleSimulator `remus100.py`, `zeta_pitch`).
pub const ZETA_PITCH: f64 = 0.8;
/// Propeller diameter assumed for the power coefficient (m): a 3-inch propeller, the size of
/// the 2.2 kgf thrusters of mini ROVs of this class.
pub const PROPELLER_DIAMETER: f64 = 0.076;
/// Bollard-pull thrust coefficient assumed for the power coefficient (Wageningen B-series,
/// 4 blades, P/D about 1, at J = 0).
pub const K_T0: f64 = 0.35;
/// Bollard-pull torque coefficient assumed for the power coefficient (same propeller).
pub const K_Q0: f64 = 0.045;

impl VehicleParams {
    /// The DST-R-100-4 of the thesis, neutrally trimmed (see the module docs).
    pub fn dst_r100_4() -> Self {
        let mass = 15.5;
        let gravity = 9.81;
        let rho = 1000.0;
        // Eq 2.36 as printed (the tensor itself, so the (1,3) entry is -I_xz).
        let inertia = [[0.292, 0.0, 0.04], [0.0, 0.724, 0.0], [0.04, 0.0, 0.817]];
        let r_b = [0.0, 0.0, -0.015];
        let added = [-43.2267, -15.8276, -43.2267, -0.5627, -0.2473, -0.5627];
        let (t_max, d, h) = (22.0, 0.095, 0.067);
        let weight = mass * gravity;
        let bg = -r_b[2];
        // Yaw: derived from r_max (Eq 4.15) under the full yaw moment.
        let n_r_lti = derived::lti_yaw_damping(t_max, d, R_MAX);
        let share = derived::quadratic_share(-1.576, -24.7, U_MAX);
        let (n_r, n_rr) = derived::split_damping(n_r_lti, share, R_MAX);
        // Roll and pitch: assumed relative damping of the restoring oscillation.
        let k_p = derived::rotational_damping(ZETA_ROLL, inertia[0][0] - added[3], weight * bg);
        let m_q = derived::rotational_damping(ZETA_PITCH, inertia[1][1] - added[4], weight * bg);
        Self {
            name: "DST-R-100-4 (neutral trim)".into(),
            mass,
            gravity,
            rho,
            inertia,
            r_g: [0.0; 3],
            r_b,
            net_buoyancy: 0.0,
            added_mass: AddedMass {
                diagonal: added,
                y_rdot: 0.0,
                z_qdot: 0.0,
                munk_moments: false,
            },
            damping: Damping {
                linear: [-1.576, -1.046, -0.03852, k_p, m_q, n_r],
                quadratic: [-24.7, -53.38, -74.09, 0.0, 0.0, n_rr],
                lti: [-34.58, -35.93, -47.59, k_p, m_q, n_r_lti],
                coupling: [0.0; 4],
            },
            thrusters: ThrusterLayout::dst_r100_4(
                d,
                h,
                t_max,
                0.1,
                derived::power_coefficient(K_Q0, K_T0, rho, PROPELLER_DIAMETER),
            ),
        }
    }

    /// The DST-R-100-4 with the buoyancy exactly as printed, B = 192.5703 N (Eq 2.38).
    pub fn dst_r100_4_as_printed() -> Self {
        let mut p = Self::dst_r100_4();
        p.name = "DST-R-100-4 (B as printed, Eq 2.38)".into();
        p.net_buoyancy = 192.5703 - p.weight();
        p
    }

    /// Weight `W = m g` (N), Eq 2.29.
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }

    /// Buoyancy `B = W + net_buoyancy` (N), Eq 2.30.
    pub fn buoyancy(&self) -> f64 {
        self.weight() + self.net_buoyancy
    }

    /// Rigid-body mass matrix `M_RB` about CO (Fossen 2011 Eq 3.44; corrects Eq 2.14,
    /// docs/decisions.md, D3).
    pub fn rigid_body_mass_matrix(&self) -> Matrix6<f64> {
        let m = self.mass;
        let s = skew(&Vector3::from(self.r_g));
        let inertia = Matrix3::from_fn(|i, j| self.inertia[i][j]);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * s));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * s));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
        out
    }

    /// Added-mass matrix `M_A = -[X_udot ...]` (Eq 2.21, with the structure of Eq 2.39).
    pub fn added_mass_matrix(&self) -> Matrix6<f64> {
        let a = &self.added_mass;
        let mut out = Matrix6::from_diagonal(&Vector6::from(a.diagonal).map(|v| -v));
        out[(1, 5)] = -a.y_rdot;
        out[(5, 1)] = -a.y_rdot;
        out[(2, 4)] = -a.z_qdot;
        out[(4, 2)] = -a.z_qdot;
        out
    }

    /// Total mass matrix `M = M_RB + M_A` (Eq 2.20, 2.39).
    pub fn mass_matrix(&self) -> Matrix6<f64> {
        self.rigid_body_mass_matrix() + self.added_mass_matrix()
    }

    /// Parse a TOML parameter set and validate it; errors name `file` and the field.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, InputError> {
        crate::input::from_toml_str(text, file)
    }

    /// Load a TOML parameter file and validate it.
    pub fn from_toml_file(path: &Path) -> Result<Self, InputError> {
        crate::input::from_file(path)
    }

    /// The parameter set as TOML text (round-trips through [`Self::from_toml_str`]).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("VehicleParams serializes to TOML")
    }

    /// Parse a parameter set in either form the command line prints it: JSON (`rov-oc params
    /// --json`, text starting with `{`) or TOML (`rov-oc params`); validated, errors name
    /// `file` and the field.
    ///
    /// ```
    /// use rov_oc::vehicle::VehicleParams;
    /// let p = VehicleParams::dst_r100_4();
    /// let json = serde_json::to_string(&p).unwrap();
    /// assert_eq!(VehicleParams::from_text(&json, "p.json").unwrap(), p);
    /// assert_eq!(VehicleParams::from_text(&p.to_toml(), "p.toml").unwrap(), p);
    /// let bad = json.replace("\"mass\":15.5", "\"mass\":-1.0");
    /// let e = VehicleParams::from_text(&bad, "p.json").unwrap_err();
    /// assert_eq!(e.to_string(), "p.json: field `mass`: must be positive");
    /// ```
    pub fn from_text(text: &str, file: &str) -> Result<Self, InputError> {
        if text.trim_start().starts_with('{') {
            crate::input::from_json_str(text, file)
        } else {
            Self::from_toml_str(text, file)
        }
    }

    /// Load a parameter file, TOML or JSON ([`Self::from_text`]).
    pub fn from_file(path: &Path) -> Result<Self, InputError> {
        let text = crate::input::read_text(path)?;
        Self::from_text(&text, &path.display().to_string())
    }

    /// The same set with the fields of `table` replaced (nested tables such as `thrusters`
    /// merge field by field), validated. A field that does not exist, or an array of another
    /// length than its field's, is an error naming it.
    ///
    /// ```
    /// use rov_oc::vehicle::VehicleParams;
    /// let base = VehicleParams::dst_r100_4();
    /// let table: toml::Table = toml::from_str("mass = 18.0\nthrusters = { t_max = 11.0 }").unwrap();
    /// let p = base.with_overrides(&table).unwrap();
    /// let t1 = &p.thrusters.units()[0];
    /// assert_eq!((p.mass, t1.forward_max, t1.reverse_max), (18.0, 11.0, 11.0));
    /// assert_eq!(t1.mount, base.thrusters.units()[0].mount);
    /// assert!(!p.same_model(&base));
    /// let typo: toml::Table = toml::from_str("masss = 18.0").unwrap();
    /// let e = base.with_overrides(&typo).unwrap_err();
    /// assert_eq!(e.field.as_deref(), Some("masss"));
    /// ```
    pub fn with_overrides(&self, table: &toml::Table) -> Result<Self, InputError> {
        let p: Self = crate::input::overlay(self, table).map_err(|m| {
            let reason = m.split("\nin `").next().unwrap_or(&m);
            let mut e = InputError::invalid("", reason);
            e.field = crate::input::field_named_in(&m);
            e
        })?;
        p.validate()?;
        Ok(p)
    }

    /// Whether `other` is the same model: every coefficient equal; the name is a label and is
    /// not compared.
    pub fn same_model(&self, other: &Self) -> bool {
        Self {
            name: String::new(),
            ..self.clone()
        } == Self {
            name: String::new(),
            ..other.clone()
        }
    }
}

impl Validate for VehicleParams {
    /// Check that every value makes physical sense: finite numbers, positive mass, density and
    /// gravity, a symmetric positive-definite inertia tensor and total mass matrix, dissipative
    /// damping, and a valid thruster layout
    /// ([`super::thrusters::ThrusterLayout::validate_fields`]).
    fn validate(&self) -> Result<(), InputError> {
        for (field, v) in self.numbers() {
            crate::input::check_finite(&field, v)?;
        }
        self.check_signs()?;
        self.thrusters.validate_fields()?;
        self.check_mass()
    }
}

impl VehicleParams {
    /// Every number with its field name, in file order.
    fn numbers(&self) -> Vec<(String, f64)> {
        let scalars = [
            ("mass", self.mass),
            ("gravity", self.gravity),
            ("rho", self.rho),
            ("net_buoyancy", self.net_buoyancy),
            ("added_mass.y_rdot", self.added_mass.y_rdot),
            ("added_mass.z_qdot", self.added_mass.z_qdot),
        ];
        let arrays: [(&str, &[f64]); 7] = [
            ("r_g", &self.r_g),
            ("r_b", &self.r_b),
            ("added_mass.diagonal", &self.added_mass.diagonal),
            ("damping.linear", &self.damping.linear),
            ("damping.quadratic", &self.damping.quadratic),
            ("damping.lti", &self.damping.lti),
            ("damping.coupling", &self.damping.coupling),
        ];
        let mut out: Vec<(String, f64)> =
            scalars.iter().map(|(f, v)| (f.to_string(), *v)).collect();
        for (name, values) in arrays {
            out.extend(
                values
                    .iter()
                    .enumerate()
                    .map(|(i, v)| (format!("{name}[{i}]"), *v)),
            );
        }
        for (i, row) in self.inertia.iter().enumerate() {
            out.extend(
                row.iter()
                    .enumerate()
                    .map(|(j, v)| (format!("inertia[{i}][{j}]"), *v)),
            );
        }
        out
    }

    /// Positive mass, gravity and density; dissipative (non-positive) damping derivatives.
    fn check_signs(&self) -> Result<(), InputError> {
        for (field, v) in [
            ("mass", self.mass),
            ("gravity", self.gravity),
            ("rho", self.rho),
        ] {
            if v <= 0.0 {
                return Err(InputError::invalid(field, "must be positive"));
            }
        }
        for (name, values) in [
            ("damping.linear", &self.damping.linear),
            ("damping.quadratic", &self.damping.quadratic),
            ("damping.lti", &self.damping.lti),
        ] {
            if let Some(i) = values.iter().position(|v| *v > 0.0) {
                return Err(InputError::invalid(
                    format!("{name}[{i}]"),
                    "damping derivatives must be zero or negative (dissipative)",
                ));
            }
        }
        Ok(())
    }

    /// A symmetric positive-definite inertia tensor and total mass matrix (Eq 2.20).
    fn check_mass(&self) -> Result<(), InputError> {
        let inertia = Matrix3::from_fn(|i, j| self.inertia[i][j]);
        if (inertia - inertia.transpose()).abs().max() > 1e-12 {
            return Err(InputError::invalid(
                "inertia",
                "the inertia tensor must be symmetric",
            ));
        }
        if nalgebra::Cholesky::new(inertia).is_none() {
            return Err(InputError::invalid(
                "inertia",
                "the inertia tensor must be positive definite",
            ));
        }
        if nalgebra::Cholesky::new(self.mass_matrix()).is_none() {
            return Err(InputError::invalid(
                "added_mass",
                "the total mass matrix M = M_RB + M_A (Eq 2.20) must be positive definite",
            ));
        }
        Ok(())
    }
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self::dst_r100_4()
    }
}
