//! Every scalar of a serializable value, in order, as `f64`, and the path of the one a test
//! picks (`entries[3].solution.trajectory[17].vel[0]`).
//!
//! The walk is a [`serde::Serializer`], so it covers every field of every type the database
//! stores, including fields added later, without a list to keep up to date. Scalars are the
//! numbers (integers converted to `f64`), booleans (0 or 1), the index of an enum's variant
//! (before its contents), and the length of every sequence and string (before its elements), so
//! that two values with the same scalars have the same shape. Paths are built only for the
//! scalar found.

use serde::ser::{self, Serialize};
use std::fmt;

/// The path of the first scalar of `value` for which `stop` is true; `None` if there is none.
pub fn find<T: Serialize + ?Sized>(value: &T, stop: impl FnMut(f64) -> bool) -> Option<String> {
    let mut w = Walker {
        path: Vec::new(),
        stop,
    };
    match value.serialize(&mut w) {
        Ok(()) => None,
        Err(Found(path)) => Some(path),
    }
}

/// Every scalar of `value`, in the order [`find`] visits them.
pub fn scalars<T: Serialize + ?Sized>(value: &T) -> Vec<f64> {
    let mut out = Vec::new();
    find(value, |x| {
        out.push(x);
        false
    });
    out
}

/// Where the walk is, and what it looks for.
struct Walker<F> {
    path: Vec<Step>,
    stop: F,
}

enum Step {
    Field(&'static str),
    Index(usize),
}

impl<F: FnMut(f64) -> bool> Walker<F> {
    fn here(&self) -> String {
        let mut s = String::new();
        for step in &self.path {
            match step {
                Step::Field(f) if s.is_empty() => s.push_str(f),
                Step::Field(f) => {
                    s.push('.');
                    s.push_str(f);
                }
                Step::Index(i) => s.push_str(&format!("[{i}]")),
            }
        }
        s
    }

    fn scalar(&mut self, v: f64) -> Result<(), Found> {
        if (self.stop)(v) {
            Err(Found(self.here()))
        } else {
            Ok(())
        }
    }

    fn at<T: Serialize + ?Sized>(&mut self, step: Step, v: &T) -> Result<(), Found> {
        self.path.push(step);
        v.serialize(&mut *self)?;
        self.path.pop();
        Ok(())
    }

    fn compound(&mut self, len: Option<usize>) -> Result<Seq<'_, F>, Found> {
        if let Some(n) = len {
            self.scalar(n as f64)?;
        }
        Ok(Seq { w: self, next: 0 })
    }
}

/// The "error" that stops the walk: the path of the scalar found.
#[derive(Debug)]
struct Found(String);

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "found at {}", self.0)
    }
}

impl std::error::Error for Found {}

impl ser::Error for Found {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Found(format!("<{msg}>"))
    }
}

/// Serializer methods of numbers: each is one scalar.
macro_rules! numbers {
    ($($name:ident($t:ty)),* $(,)?) => {
        $(fn $name(self, v: $t) -> Result<(), Found> { self.scalar(v as f64) })*
    };
}

impl<'a, F: FnMut(f64) -> bool> ser::Serializer for &'a mut Walker<F> {
    type Ok = ();
    type Error = Found;
    type SerializeSeq = Seq<'a, F>;
    type SerializeTuple = Seq<'a, F>;
    type SerializeTupleStruct = Seq<'a, F>;
    type SerializeTupleVariant = Seq<'a, F>;
    type SerializeMap = Seq<'a, F>;
    type SerializeStruct = Seq<'a, F>;
    type SerializeStructVariant = Seq<'a, F>;

    numbers!(
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_f32(f32),
        serialize_f64(f64),
    );

    fn serialize_bool(self, v: bool) -> Result<(), Found> {
        self.scalar(f64::from(u8::from(v)))
    }
    fn serialize_char(self, v: char) -> Result<(), Found> {
        self.scalar(f64::from(u32::from(v)))
    }
    fn serialize_str(self, v: &str) -> Result<(), Found> {
        self.scalar(v.len() as f64)
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<(), Found> {
        self.scalar(v.len() as f64)
    }
    fn serialize_none(self) -> Result<(), Found> {
        self.scalar(0.0)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Found> {
        self.scalar(1.0)?;
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, i: u32, _: &'static str) -> Result<(), Found> {
        self.scalar(f64::from(i))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Found> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        i: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<(), Found> {
        self.scalar(f64::from(i))?;
        self.at(Step::Field(variant), v)
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Seq<'a, F>, Found> {
        self.compound(len)
    }
    fn serialize_tuple(self, _: usize) -> Result<Seq<'a, F>, Found> {
        self.compound(None)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Seq<'a, F>, Found> {
        self.compound(None)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        i: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Seq<'a, F>, Found> {
        self.scalar(f64::from(i))?;
        self.compound(None)
    }
    fn serialize_map(self, len: Option<usize>) -> Result<Seq<'a, F>, Found> {
        self.compound(len)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Seq<'a, F>, Found> {
        self.compound(None)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        i: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Seq<'a, F>, Found> {
        self.scalar(f64::from(i))?;
        self.compound(None)
    }
}

/// A compound value being walked: elements are numbered, fields named.
struct Seq<'a, F> {
    w: &'a mut Walker<F>,
    next: usize,
}

impl<F: FnMut(f64) -> bool> Seq<'_, F> {
    fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        let i = self.next;
        self.next += 1;
        self.w.at(Step::Index(i), v)
    }
}

macro_rules! elements {
    ($($tr:ident :: $m:ident),* $(,)?) => {
        $(impl<F: FnMut(f64) -> bool> ser::$tr for Seq<'_, F> {
            type Ok = ();
            type Error = Found;
            fn $m<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
                self.element(v)
            }
            fn end(self) -> Result<(), Found> {
                Ok(())
            }
        })*
    };
}

elements!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field,
);

macro_rules! fields {
    ($($tr:ident),* $(,)?) => {
        $(impl<F: FnMut(f64) -> bool> ser::$tr for Seq<'_, F> {
            type Ok = ();
            type Error = Found;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                key: &'static str,
                v: &T,
            ) -> Result<(), Found> {
                self.w.at(Step::Field(key), v)
            }
            fn end(self) -> Result<(), Found> {
                Ok(())
            }
        })*
    };
}

fields!(SerializeStruct, SerializeStructVariant);

impl<F: FnMut(f64) -> bool> ser::SerializeMap for Seq<'_, F> {
    type Ok = ();
    type Error = Found;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, _: &T) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Found> {
        self.element(v)
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Serialize)]
    struct Inner {
        v: [f64; 2],
    }

    #[derive(Serialize)]
    struct Outer {
        n: u64,
        a: Option<f64>,
        list: Vec<Inner>,
        e: Result<f64, f64>,
    }

    fn non_finite(o: &Outer) -> Option<String> {
        find(o, |x| !x.is_finite())
    }

    #[test]
    fn scalars_are_found_by_their_path() {
        let mut o = Outer {
            n: 3,
            a: Some(1.0),
            list: vec![Inner { v: [0.0, 1.0] }, Inner { v: [2.0, 3.0] }],
            e: Ok(1.0),
        };
        // n, Some, a, len, v[0] x2, v[1] x2, Ok's index, its value.
        assert_eq!(
            scalars(&o),
            vec![3.0, 1.0, 1.0, 2.0, 0.0, 1.0, 2.0, 3.0, 0.0, 1.0]
        );
        assert_eq!(non_finite(&o), None);
        o.list[1].v[1] = f64::NAN;
        assert_eq!(non_finite(&o).as_deref(), Some("list[1].v[1]"));
        o.a = Some(f64::INFINITY);
        assert_eq!(non_finite(&o).as_deref(), Some("a"));
        o.a = None;
        o.list.clear();
        o.e = Err(f64::NEG_INFINITY);
        assert_eq!(non_finite(&o).as_deref(), Some("e.Err"));
        assert_eq!(find(&o, |x| x == 0.0).as_deref(), Some("a"));
        assert_eq!(find(&o, |x| x == 3.0).as_deref(), Some("n"));
    }
}
