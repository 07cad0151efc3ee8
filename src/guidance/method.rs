//! The guidance methods a mission can be flown with, by name. `crate::scenario::fly` flies a
//! scenario with any of them.

use serde::{Deserialize, Serialize};

/// A guidance method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Line-of-sight waypoint guidance (Sec 5.2): steer at the active waypoint.
    Los,
    /// Integral line-of-sight path following along the legs ([`super::path`]).
    Ilos,
    /// Adaptive line-of-sight path following along the legs ([`super::path`]).
    Alos,
    /// Optimal-control waypoint guidance on database look-ups (Algorithm 2).
    Oc,
    /// The whole mission planned for its energy in its time, each leg an OCP, re-planned from
    /// the actual state ([`super::plan`], [`crate::plan`]).
    Plan,
}

impl Method {
    /// Every method, in the order reports list them.
    pub const ALL: [Method; 5] = [
        Method::Los,
        Method::Ilos,
        Method::Alos,
        Method::Oc,
        Method::Plan,
    ];

    /// The method's name as printed and parsed.
    pub fn name(self) -> &'static str {
        match self {
            Method::Los => "los",
            Method::Ilos => "ilos",
            Method::Alos => "alos",
            Method::Oc => "oc",
            Method::Plan => "plan",
        }
    }

    /// One line on the method, for help texts.
    pub fn about(self) -> &'static str {
        match self {
            Method::Los => "Line-of-sight waypoint guidance (Sec 5.2)",
            Method::Ilos => "Integral line-of-sight path following along the legs",
            Method::Alos => "Adaptive line-of-sight path following along the legs",
            Method::Oc => {
                "Optimal-control waypoint guidance on database look-ups (Sec 5.3.3-5.3.5, Algorithm 2)"
            }
            Method::Plan => {
                "The mission planned for least energy in its time, each leg an OCP, re-planned when off it"
            }
        }
    }

    /// `true` for the methods that fly a database's entries (they need one, built for the
    /// vehicle flown, and take Algorithm 2's distance constant `kappa`).
    pub fn uses_database(self) -> bool {
        match self {
            Method::Los | Method::Ilos | Method::Alos => false,
            Method::Oc | Method::Plan => true,
        }
    }

    /// Every method's name, comma-separated, for messages.
    pub fn names() -> String {
        Method::ALL.map(Method::name).join(", ")
    }

    /// Parse a comma-separated list (`"los,ilos,oc"`); duplicates are kept once, in order.
    pub fn parse_list(text: &str) -> Result<Vec<Method>, String> {
        let mut out = Vec::new();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let m: Method = part.parse()?;
            if !out.contains(&m) {
                out.push(m);
            }
        }
        if out.is_empty() {
            return Err(format!(
                "`{text}`: give at least one method ({})",
                Method::names()
            ));
        }
        Ok(out)
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Method {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown method `{s}`: expected one of {}", Method::names()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse_in_order_without_duplicates() {
        assert_eq!(
            Method::parse_list("los, oc,los,ILOS").unwrap(),
            vec![Method::Los, Method::Oc, Method::Ilos]
        );
        assert!(Method::parse_list("los,pid").unwrap_err().contains("pid"));
        assert!(Method::parse_list(" , ").is_err());
    }
}
