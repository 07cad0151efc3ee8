//! Vehicles by name: the parameter sets that `--params NAME` selects wherever a parameter file
//! is taken (docs/parameters.md, "Presets"; docs/decisions.md, D92).
//!
//! * `dst-r100-4`: the thesis' vehicle, [`VehicleParams::dst_r100_4`] (the default).
//! * `bluerov2-heavy`: Blue Robotics' BlueROV2 Heavy, eight T200 thrusters (four vectored
//!   horizontal at 45 deg, four vertical), the file `vehicles/bluerov2-heavy.toml` compiled in:
//!   von Benzon et al. (2022) for the hull, ArduSub's vectored-6DOF frame for the layout,
//!   Blue Robotics' T200 bench data (September 2019) at 16 V for the limits and the power
//!   per direction. Every value's source is in that file's comments and in
//!   docs/bluerov2-heavy.md.

use super::VehicleParams;

/// The BlueROV2 Heavy's parameter file, with a comment giving each value's source.
pub const BLUEROV2_HEAVY_TOML: &str = include_str!("../../vehicles/bluerov2-heavy.toml");

/// A vehicle selectable by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// The thesis' DST-R-100-4, neutrally trimmed.
    DstR100_4,
    /// The BlueROV2 Heavy ([`BLUEROV2_HEAVY_TOML`]).
    Bluerov2Heavy,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Preset; 2] = [Preset::DstR100_4, Preset::Bluerov2Heavy];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Preset::DstR100_4 => "dst-r100-4",
            Preset::Bluerov2Heavy => "bluerov2-heavy",
        }
    }

    /// The preset called `name`, if any.
    pub fn named(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The preset `params` is the same model of (every coefficient equal, the name not
    /// compared: [`VehicleParams::same_model`]), if any.
    pub fn of(params: &VehicleParams) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.params().same_model(params))
    }

    /// Its parameter set.
    pub fn params(self) -> VehicleParams {
        match self {
            Preset::DstR100_4 => VehicleParams::dst_r100_4(),
            Preset::Bluerov2Heavy => {
                VehicleParams::from_toml_str(BLUEROV2_HEAVY_TOML, "vehicles/bluerov2-heavy.toml")
                    .expect("the shipped BlueROV2 Heavy file is valid (test)")
            }
        }
    }

    /// Its parameter file as text: for a shipped file, that file with its comments (each
    /// value's source); for the DST-R-100-4, [`VehicleParams::to_toml`] (its sources are in
    /// docs/parameters.md). Either reads back as [`Self::params`].
    pub fn text(self) -> String {
        match self {
            Preset::DstR100_4 => VehicleParams::dst_r100_4().to_toml(),
            Preset::Bluerov2Heavy => BLUEROV2_HEAVY_TOML.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_is_found_by_its_name_and_its_text_reads_back() {
        for p in Preset::ALL {
            assert_eq!(Preset::named(p.name()), Some(p));
            let back = VehicleParams::from_toml_str(&p.text(), p.name()).unwrap();
            assert_eq!(back, p.params(), "{}", p.name());
        }
        assert_eq!(Preset::named("bluerov2"), None);
    }
}
