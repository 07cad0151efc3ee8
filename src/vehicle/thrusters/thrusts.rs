//! [`Thrusts`]: one number per thruster of a layout, in layout order, on the stack.

use super::MAX_THRUSTERS;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::ops::{Deref, DerefMut};

/// One value per thruster (N): thrusts, commands, their rates or their total variation. A
/// fixed capacity of [`MAX_THRUSTERS`] with a length, so that it is `Copy` and never allocates
/// (the simulator and the optimal-control problem move it at every step); it reads as a slice
/// (`t[i]`, `t.iter()`, `t.len()`) and serializes as an array of its `len()` values, as a
/// four-thruster `[f64; 4]` did.
#[derive(Clone, Copy, Default)]
pub struct Thrusts {
    v: [f64; MAX_THRUSTERS],
    n: usize,
}

impl Thrusts {
    /// `n` zeros (every thruster off). Panics if `n > MAX_THRUSTERS`: layouts are validated
    /// to at most that many.
    #[inline]
    pub fn zeros(n: usize) -> Self {
        assert!(n <= MAX_THRUSTERS, "{n} thrusters; at most {MAX_THRUSTERS}");
        Self {
            v: [0.0; MAX_THRUSTERS],
            n,
        }
    }

    /// The values of `s` (at most [`MAX_THRUSTERS`]).
    #[inline]
    pub fn from_slice(s: &[f64]) -> Self {
        let mut t = Self::zeros(s.len());
        t.v[..s.len()].copy_from_slice(s);
        t
    }

    /// `n` values `f(0) .. f(n - 1)`.
    #[inline]
    pub fn from_fn(n: usize, mut f: impl FnMut(usize) -> f64) -> Self {
        let mut t = Self::zeros(n);
        for (i, v) in t.v[..n].iter_mut().enumerate() {
            *v = f(i);
        }
        t
    }

    /// The same length, each value mapped by `f`.
    pub fn map(&self, mut f: impl FnMut(f64) -> f64) -> Self {
        Self::from_fn(self.n, |i| f(self.v[i]))
    }

    /// The first `n` values, padded with zeros (thrusters off) if there are fewer.
    pub fn resized(&self, n: usize) -> Self {
        let mut t = Self::zeros(n);
        let k = n.min(self.n);
        t.v[..k].copy_from_slice(&self.v[..k]);
        t
    }

    /// The values as a fixed-size array of `N = len()` (the optimal-control problem's kernels
    /// are compiled for each thruster count).
    #[inline]
    pub fn array<const N: usize>(&self) -> [f64; N] {
        debug_assert_eq!(N, self.n);
        std::array::from_fn(|i| self.v[i])
    }
}

impl<const N: usize> From<[f64; N]> for Thrusts {
    fn from(a: [f64; N]) -> Self {
        Self::from_slice(&a)
    }
}

impl Deref for Thrusts {
    type Target = [f64];
    #[inline]
    fn deref(&self) -> &[f64] {
        &self.v[..self.n]
    }
}

impl DerefMut for Thrusts {
    #[inline]
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.v[..self.n]
    }
}

impl AsRef<[f64]> for Thrusts {
    fn as_ref(&self) -> &[f64] {
        self
    }
}

impl PartialEq for Thrusts {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl fmt::Debug for Thrusts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl IntoIterator for Thrusts {
    type Item = f64;
    type IntoIter = std::iter::Take<std::array::IntoIter<f64, MAX_THRUSTERS>>;
    fn into_iter(self) -> Self::IntoIter {
        self.v.into_iter().take(self.n)
    }
}

impl<'a> IntoIterator for &'a Thrusts {
    type Item = &'a f64;
    type IntoIter = std::slice::Iter<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl FromIterator<f64> for Thrusts {
    /// At most [`MAX_THRUSTERS`] values; panics beyond.
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Self {
        let mut t = Self::zeros(0);
        for v in iter {
            assert!(t.n < MAX_THRUSTERS, "more than {MAX_THRUSTERS} thrusters");
            t.v[t.n] = v;
            t.n += 1;
        }
        t
    }
}

impl Serialize for Thrusts {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (**self).serialize(s)
    }
}

impl<'de> Deserialize<'de> for Thrusts {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        if v.len() > MAX_THRUSTERS {
            return Err(serde::de::Error::custom(format!(
                "{} thrusts; a layout has at most {MAX_THRUSTERS} thrusters",
                v.len()
            )));
        }
        Ok(Self::from_slice(&v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_and_writes_as_an_array_of_its_length() {
        let t = Thrusts::from([1.0, -2.5, 0.0, 3.0]);
        assert_eq!(serde_json::to_string(&t).unwrap(), "[1.0,-2.5,0.0,3.0]");
        let back: Thrusts = serde_json::from_str("[1.0,-2.5,0.0,3.0]").unwrap();
        assert_eq!(back, t);
        assert_eq!((t.len(), t[1]), (4, -2.5));
        let e = serde_json::from_str::<Thrusts>("[0,0,0,0,0,0,0,0,0]").unwrap_err();
        assert!(e.to_string().contains("at most 8"), "{e}");
    }

    #[test]
    fn resizing_pads_with_zeros_and_truncates() {
        let t = Thrusts::from([1.0, 2.0]);
        assert_eq!(t.resized(4), Thrusts::from([1.0, 2.0, 0.0, 0.0]));
        assert_eq!(t.resized(1), Thrusts::from([1.0]));
        assert_eq!(t.map(|v| 2.0 * v).array::<2>(), [2.0, 4.0]);
        assert_eq!(t.into_iter().sum::<f64>(), 3.0);
    }
}
