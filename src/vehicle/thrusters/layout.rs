//! [`ThrusterLayout`]: a vehicle's thrusters as data, as the parameter file gives them, with
//! the preset of the thesis' DST-R-100-4 ([`ThrusterLayout::dst_r100_4`]).

use super::power::{PowerLaw, PowerMap, MAX_EXPONENT};
use super::set::{ThrusterSet, Unit};
use super::MAX_THRUSTERS;
use crate::input::{check_finite, InputError};
use serde::{Deserialize, Serialize};

/// Where a thruster acts: its position and direction in the body frame, or its allocation
/// column directly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mount {
    /// At `position` (m, body axes from CO), pushing along `direction` (any length; only its
    /// direction counts) when the thrust is positive.
    Placed {
        /// `[x, y, z]` (m).
        position: [f64; 3],
        /// `[x, y, z]`, not zero.
        direction: [f64; 3],
    },
    /// The generalized force `[X, Y, Z, K, M, N]` of one newton of thrust.
    Column([f64; 6]),
}

impl Mount {
    /// The allocation column `[e; r x e]` with `e` the unit direction (Eq 4.12 for the
    /// DST-R-100-4's four), zeros without sign.
    pub fn column(&self) -> [f64; 6] {
        let c = match *self {
            Mount::Column(c) => c,
            Mount::Placed {
                position: r,
                direction: d,
            } => {
                let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let e = d.map(|v| v / len);
                [
                    e[0],
                    e[1],
                    e[2],
                    r[1] * e[2] - r[2] * e[1],
                    r[2] * e[0] - r[0] * e[2],
                    r[0] * e[1] - r[1] * e[0],
                ]
            }
        };
        // `-0.0 + 0.0 == +0.0`: a zero moment arm gives a plain zero.
        c.map(|v| v + 0.0)
    }
}

/// One thruster.
#[derive(Debug, Clone, PartialEq)]
pub struct Thruster {
    /// A label (`T1 port`).
    pub name: String,
    /// Where and which way it acts.
    pub mount: Mount,
    /// Largest forward (positive) thrust (N).
    pub forward_max: f64,
    /// Largest reverse thrust, as a magnitude (N); real thrusters give less in reverse.
    pub reverse_max: f64,
    /// Time constant of the first-order response to its command (s); 0 is instantaneous.
    pub time_constant: f64,
    /// Electrical power against thrust.
    pub power: PowerMap,
}

/// A vehicle's thrusters, at most [`MAX_THRUSTERS`] (the module docs give the design). The
/// thrusters themselves are read with [`Self::units`]; a changed layout is made with
/// [`Self::new`] or [`Self::with_units`], which compile it again ([`Self::all`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LayoutFile", into = "LayoutFile")]
pub struct ThrusterLayout {
    units: Vec<Thruster>,
    xi: f64,
    all: ThrusterSet,
}

impl ThrusterLayout {
    /// The layout of `units` (at most [`MAX_THRUSTERS`]; check it with
    /// [`Self::validate_fields`]) whose OCP effort is measured in units of `xi` (W): the power
    /// coefficient of the thesis' law `xi |T|^1.5`, Eq 5.11's `lambda` multiplying
    /// `energy / xi`.
    pub fn new(units: Vec<Thruster>, xi: f64) -> Result<Self, String> {
        if units.len() > MAX_THRUSTERS {
            return Err(format!(
                "{} thrusters; a layout has at most {MAX_THRUSTERS}",
                units.len()
            ));
        }
        let all = set_of(&units, &(0..units.len()).collect::<Vec<_>>(), xi);
        Ok(Self { units, xi, all })
    }

    /// The DST-R-100-4's four thrusters (Eq 4.12; docs/decisions.md, D14): T1 port and T2
    /// starboard forward at `y = -+d`, T3 lateral `h` ahead of CO, T4 vertical at CO; every
    /// one with limit `t_max` both ways, response time constant `time_constant` and power
    /// `xi |T|^1.5`.
    pub fn dst_r100_4(d: f64, h: f64, t_max: f64, time_constant: f64, xi: f64) -> Self {
        let unit = |name: &str, position, direction| Thruster {
            name: name.into(),
            mount: Mount::Placed {
                position,
                direction,
            },
            forward_max: t_max,
            reverse_max: t_max,
            time_constant,
            power: PowerMap::symmetric(PowerLaw::thesis(xi)),
        };
        let units = vec![
            unit("T1 port", [0.0, -d, 0.0], [1.0, 0.0, 0.0]),
            unit("T2 starboard", [0.0, d, 0.0], [1.0, 0.0, 0.0]),
            unit("T3 lateral", [h, 0.0, 0.0], [0.0, 1.0, 0.0]),
            unit("T4 vertical", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ];
        Self::new(units, xi).expect("four thrusters")
    }

    /// The thrusters, in layout order.
    pub fn units(&self) -> &[Thruster] {
        &self.units
    }

    /// Number of thrusters.
    pub fn len(&self) -> usize {
        self.units.len()
    }

    /// Whether the layout has no thruster.
    pub fn is_empty(&self) -> bool {
        self.units.is_empty()
    }

    /// The power scale `xi` of the OCP's effort (W; see [`Self::new`]).
    pub fn xi(&self) -> f64 {
        self.xi
    }

    /// Every thruster, compiled: the one place of the thruster formulas.
    pub fn all(&self) -> &ThrusterSet {
        &self.all
    }

    /// The thrusters that act in the horizontal plane (a force `X` or `Y` or a yaw moment `N`):
    /// the yaw plane's, the vertical ones holding the depth (T1..T3 of the DST-R-100-4).
    pub fn horizontal(&self) -> ThrusterSet {
        let acts = |t: &Thruster| {
            let c = t.mount.column();
            c[0] != 0.0 || c[1] != 0.0 || c[5] != 0.0
        };
        let which: Vec<usize> = (0..self.units.len())
            .filter(|&i| acts(&self.units[i]))
            .collect();
        set_of(&self.units, &which, self.xi)
    }

    /// The same layout with `f` applied to every thruster (e.g. another limit), compiled again.
    pub fn with_units(&self, mut f: impl FnMut(&mut Thruster)) -> Self {
        let mut units = self.units.clone();
        units.iter_mut().for_each(&mut f);
        Self::new(units, self.xi).expect("as many thrusters as before")
    }

    /// Check every value (fields named below `thrusters`): finite numbers, a non-zero
    /// direction, positive forward and non-negative reverse limits, a non-negative time
    /// constant, convex power laws, a positive `xi`, and at least one thruster.
    pub fn validate_fields(&self) -> Result<(), InputError> {
        let bad = |f: String, r: &str| Err(InputError::invalid(format!("thrusters.{f}"), r));
        if self.units.is_empty() {
            return bad("unit".into(), "a vehicle needs at least one thruster");
        }
        if !(self.xi.is_finite() && self.xi > 0.0) {
            return bad("xi".into(), "must be positive");
        }
        for (i, t) in self.units.iter().enumerate() {
            let at = |f: &str| format!("unit[{i}].{f}");
            for (f, v) in numbers(t) {
                check_finite(&format!("thrusters.{}", at(&f)), v)?;
            }
            if let Mount::Placed { direction, .. } = t.mount {
                if direction.iter().all(|v| *v == 0.0) {
                    return bad(at("direction"), "must not be zero");
                }
            }
            if t.mount.column().iter().all(|v| *v == 0.0) {
                return bad(
                    at("column"),
                    "the thruster must produce a force or a moment",
                );
            }
            if t.forward_max <= 0.0 {
                return bad(at("forward_max"), "must be positive");
            }
            if t.reverse_max < 0.0 {
                return bad(at("reverse_max"), "must be zero or positive");
            }
            if t.time_constant < 0.0 {
                return bad(at("time_constant"), "must be zero or positive");
            }
            for (dir, law) in [("", &t.power.forward), ("reverse.", &t.power.reverse)] {
                if law.coefficient <= 0.0 {
                    return bad(at(&format!("power.{dir}coefficient")), "must be positive");
                }
                if !(law.exponent > 1.0 && law.exponent <= MAX_EXPONENT) {
                    let r = format!(
                        "{} is outside (1, {MAX_EXPONENT}]: a power law must be convex",
                        law.exponent
                    );
                    return bad(at(&format!("power.{dir}exponent")), &r);
                }
            }
        }
        let rows = self.all.independent_rows();
        const NAMES: [&str; 6] = ["X", "Y", "Z", "K", "M", "N"];
        for r in [0, 1, 2, 5] {
            if self.all.acts_on(r) && !rows[r] {
                let reason = format!(
                    "the thrusters produce `{}` only together with other forces: the \
                     autopilots command X, Y, Z and N each on its own",
                    NAMES[r]
                );
                return bad("unit".into(), &reason);
            }
        }
        Ok(())
    }
}

/// The numbers of thruster `t` with their field names (below `unit[i]`).
fn numbers(t: &Thruster) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    match t.mount {
        Mount::Placed {
            position,
            direction,
        } => {
            for (name, v) in [("position", position), ("direction", direction)] {
                out.extend(
                    v.iter()
                        .enumerate()
                        .map(|(k, x)| (format!("{name}[{k}]"), *x)),
                );
            }
        }
        Mount::Column(c) => out.extend(
            c.iter()
                .enumerate()
                .map(|(k, x)| (format!("column[{k}]"), *x)),
        ),
    }
    let p = &t.power;
    out.extend([
        ("forward_max".into(), t.forward_max),
        ("reverse_max".into(), t.reverse_max),
        ("time_constant".into(), t.time_constant),
        ("power.coefficient".into(), p.forward.coefficient),
        ("power.exponent".into(), p.forward.exponent),
        ("power.reverse.coefficient".into(), p.reverse.coefficient),
        ("power.reverse.exponent".into(), p.reverse.exponent),
    ]);
    out
}

/// The compiled set of thrusters `which` of `units`.
fn set_of(units: &[Thruster], which: &[usize], xi: f64) -> ThrusterSet {
    let picked: Vec<Unit> = which
        .iter()
        .map(|&i| {
            let t = &units[i];
            Unit {
                index: i,
                column: t.mount.column(),
                reverse_max: t.reverse_max,
                forward_max: t.forward_max,
                time_constant: t.time_constant,
                power: t.power,
            }
        })
        .collect();
    ThrusterSet::new(&picked, units.len(), xi)
}

/// The `[thrusters]` table of a parameter file (docs/parameters.md): layout-wide defaults and
/// `[[thrusters.unit]]` entries; or, as files before layouts were data, the DST-R-100-4's
/// four from `d` and `h`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LayoutFile {
    /// Limit of every unit that gives none, both directions (N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    t_max: Option<f64>,
    /// Time constant of every unit that gives none (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    time_constant: Option<f64>,
    /// `xi`: the power coefficient of every unit that gives no power law (`xi |T|^1.5`) and
    /// the scale of the OCP's effort.
    xi: f64,
    /// The DST-R-100-4's yaw arm of the forward pair (m), Eq 4.12: with `h`, its four.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    d: Option<f64>,
    /// The DST-R-100-4's yaw arm of the lateral thruster (m), Eq 4.12.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    h: Option<f64>,
    /// The thrusters.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    unit: Vec<UnitFile>,
}

/// One `[[thrusters.unit]]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct UnitFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    position: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    direction: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    column: Option<[f64; 6]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    forward_max: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    reverse_max: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    time_constant: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    power: Option<PowerFile>,
}

/// A unit's `power`: one law, and another for reverse thrust if it differs.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PowerFile {
    coefficient: f64,
    exponent: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    reverse: Option<PowerLaw>,
}

impl TryFrom<LayoutFile> for ThrusterLayout {
    type Error = String;

    fn try_from(f: LayoutFile) -> Result<Self, String> {
        let layout = if f.unit.is_empty() {
            let need = |v: Option<f64>, name: &str| {
                v.ok_or_else(|| {
                    format!(
                        "missing field `{name}`: the thrusters are the DST-R-100-4's four from \
                         `d` and `h` (Eq 4.12), or a list of `[[thrusters.unit]]`"
                    )
                })
            };
            ThrusterLayout::dst_r100_4(
                need(f.d, "d")?,
                need(f.h, "h")?,
                need(f.t_max, "t_max")?,
                need(f.time_constant, "time_constant")?,
                f.xi,
            )
        } else {
            if let Some(k) = [("d", f.d), ("h", f.h)].iter().find(|(_, v)| v.is_some()) {
                return Err(format!(
                    "field `{}`: give either `d` and `h` (the DST-R-100-4's four thrusters, \
                     Eq 4.12) or `[[thrusters.unit]]` entries, not both",
                    k.0
                ));
            }
            let units = f
                .unit
                .iter()
                .enumerate()
                .map(|(i, u)| u.resolve(i, &f))
                .collect::<Result<Vec<_>, _>>()?;
            for (name, given, used) in [
                (
                    "t_max",
                    f.t_max.is_some(),
                    f.unit
                        .iter()
                        .any(|u| u.forward_max.is_none() || u.reverse_max.is_none()),
                ),
                (
                    "time_constant",
                    f.time_constant.is_some(),
                    f.unit.iter().any(|u| u.time_constant.is_none()),
                ),
            ] {
                if given && !used {
                    return Err(format!(
                        "field `{name}`: every unit gives its own, so this default would be \
                         ignored: change the units' instead"
                    ));
                }
            }
            ThrusterLayout::new(units, f.xi)?
        };
        Ok(layout)
    }
}

impl UnitFile {
    /// The thruster of entry `i`, with the defaults of `f`.
    fn resolve(&self, i: usize, f: &LayoutFile) -> Result<Thruster, String> {
        let at = |field: &str, what: &str| format!("field `unit[{i}].{field}`: {what}");
        let mount = match (self.position, self.direction, self.column) {
            (Some(position), Some(direction), None) => Mount::Placed {
                position,
                direction,
            },
            (None, None, Some(c)) => Mount::Column(c),
            _ => {
                return Err(at(
                    "position",
                    "give `position` and `direction`, or `column`, not both",
                ))
            }
        };
        let default = |v: Option<f64>, d: Option<f64>, field: &str, from: &str| {
            v.or(d).ok_or_else(|| {
                at(
                    field,
                    &format!("missing (and no `thrusters.{from}` to default to)"),
                )
            })
        };
        let power = match &self.power {
            None => PowerMap::symmetric(PowerLaw::thesis(f.xi)),
            Some(p) => {
                let forward = PowerLaw {
                    coefficient: p.coefficient,
                    exponent: p.exponent,
                };
                PowerMap {
                    forward,
                    reverse: p.reverse.unwrap_or(forward),
                }
            }
        };
        Ok(Thruster {
            name: self.name.clone().unwrap_or_else(|| format!("T{}", i + 1)),
            mount,
            forward_max: default(self.forward_max, f.t_max, "forward_max", "t_max")?,
            reverse_max: default(self.reverse_max, f.t_max, "reverse_max", "t_max")?,
            time_constant: default(
                self.time_constant,
                f.time_constant,
                "time_constant",
                "time_constant",
            )?,
            power,
        })
    }
}

/// The value all `values` share, if any.
fn common(values: impl Iterator<Item = f64>) -> Option<f64> {
    let mut it = values;
    let first = it.next()?;
    it.all(|v| v == first).then_some(first)
}

impl From<ThrusterLayout> for LayoutFile {
    /// The compact form: a value every unit shares is written once as the layout's default
    /// (`t_max` when every limit is the same both ways), a unit's power law only when it is not
    /// `xi |T|^1.5`.
    fn from(l: ThrusterLayout) -> Self {
        let u = &l.units;
        let t_max = common(u.iter().flat_map(|t| [t.forward_max, t.reverse_max]));
        let time_constant = common(u.iter().map(|t| t.time_constant));
        let thesis = PowerMap::symmetric(PowerLaw::thesis(l.xi));
        let unit = u
            .iter()
            .map(|t| {
                let (position, direction, column) = match t.mount {
                    Mount::Placed {
                        position,
                        direction,
                    } => (Some(position), Some(direction), None),
                    Mount::Column(c) => (None, None, Some(c)),
                };
                UnitFile {
                    name: Some(t.name.clone()),
                    position,
                    direction,
                    column,
                    forward_max: t_max.is_none().then_some(t.forward_max),
                    reverse_max: t_max.is_none().then_some(t.reverse_max),
                    time_constant: time_constant.is_none().then_some(t.time_constant),
                    power: (t.power != thesis).then(|| PowerFile {
                        coefficient: t.power.forward.coefficient,
                        exponent: t.power.forward.exponent,
                        reverse: (!t.power.is_symmetric()).then_some(t.power.reverse),
                    }),
                }
            })
            .collect();
        LayoutFile {
            t_max,
            time_constant,
            xi: l.xi,
            d: None,
            h: None,
            unit,
        }
    }
}
