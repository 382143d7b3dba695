//! A document's JSON value with only what some paths reach: a study reads a
//! few numbers of each case's document, and building the whole value (every
//! side, method and curve) cost more than the static analysis itself.
//!
//! The value is what [`super::document_value`] gives, pruned: an object keeps
//! the keys that a path goes through, an array the elements that a path
//! indexes (the others are null, so that every index stays in place), and
//! what a path ends at is converted whole by serde_json. So following a path
//! gives the same JSON as in the whole document, bit for bit. What no path
//! reaches is never serialised.

use overturn_study::Segment;
use serde::ser::{self, Serialize};
use serde_json::{Map, Value};

use super::Document;

/// The document `{schema, body}` pruned to `paths` (each a parsed path such as
/// `sides.right.general.overturn_deg`); `None` if the body cannot be serialised.
pub fn document_value_at<T: Serialize>(schema: &str, body: &T, paths: &[Vec<Segment>]) -> Option<Value> {
    let rest: Vec<&[Segment]> = paths.iter().map(Vec::as_slice).collect();
    Document { schema, body }
        .serialize(Pruner {
            rest: &rest,
            all: false,
        })
        .ok()
}

/// Serialises one value, knowing which paths go on from it (`rest`: each
/// path's segments still to follow).
#[derive(Clone, Copy)]
struct Pruner<'a, 'p> {
    rest: &'a [&'p [Segment]],
    /// Keep everything below (an enum's variant with data that a path enters).
    all: bool,
}

#[derive(Debug)]
struct Error(String);

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}

impl ser::Error for Error {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Error(msg.to_string())
    }
}

fn whole<T: Serialize + ?Sized>(v: &T) -> Result<Value, Error> {
    serde_json::to_value(v).map_err(|e| Error(e.to_string()))
}

impl<'a, 'p> Pruner<'a, 'p> {
    /// A path ends here: this value is wanted whole.
    fn ends_here(&self) -> bool {
        self.all || self.rest.iter().any(|r| r.is_empty())
    }

    /// For the fields of an enum's variant: all of them if a path enters it.
    fn variant(self, variant: &str) -> Pruner<'a, 'p> {
        let all = self.ends_here() || !self.through_key(variant).is_empty();
        Pruner { rest: self.rest, all }
    }

    /// The paths that go on through `step`, with their segments after it.
    fn through(&self, step: impl Fn(&Segment) -> bool) -> Vec<&'p [Segment]> {
        self.rest
            .iter()
            .filter(|r| r.first().is_some_and(&step))
            .map(|r| &r[1..])
            .collect()
    }

    fn through_key(&self, key: &str) -> Vec<&'p [Segment]> {
        self.through(|s| matches!(s, Segment::Key(k) if k == key))
    }
}

macro_rules! scalars {
    ($($f:ident: $t:ty),*) => {
        $(fn $f(self, v: $t) -> Result<Value, Error> { whole(&v) })*
    };
}

impl<'a, 'p> ser::Serializer for Pruner<'a, 'p> {
    type Ok = Value;
    type Error = Error;
    type SerializeSeq = Seq<'a, 'p>;
    type SerializeTuple = Seq<'a, 'p>;
    type SerializeTupleStruct = Seq<'a, 'p>;
    type SerializeTupleVariant = Variant<Seq<'a, 'p>>;
    type SerializeMap = Object<'a, 'p>;
    type SerializeStruct = Object<'a, 'p>;
    type SerializeStructVariant = Variant<Object<'a, 'p>>;

    scalars!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
        serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64, serialize_f32: f32,
        serialize_f64: f64, serialize_char: char, serialize_str: &str, serialize_bytes: &[u8]);

    fn serialize_none(self) -> Result<Value, Error> {
        Ok(Value::Null)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<Value, Error> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<Value, Error> {
        Ok(Value::Null)
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<Value, Error> {
        Ok(Value::Null)
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, variant: &'static str) -> Result<Value, Error> {
        Ok(Value::String(variant.to_string()))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> Result<Value, Error> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<Value, Error> {
        if self.ends_here() {
            return whole(&VariantOf(variant, v));
        }
        let mut m = Map::new();
        let rest = self.through_key(variant);
        if !rest.is_empty() {
            m.insert(
                variant.to_string(),
                v.serialize(Pruner {
                    rest: &rest,
                    all: false,
                })?,
            );
        }
        Ok(Value::Object(m))
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Seq<'a, 'p>, Error> {
        Ok(Seq {
            pruner: self,
            items: Vec::with_capacity(if self.ends_here() { len.unwrap_or(0) } else { 0 }),
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<Seq<'a, 'p>, Error> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<Seq<'a, 'p>, Error> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Variant<Seq<'a, 'p>>, Error> {
        Ok(Variant {
            variant,
            inner: self.variant(variant).serialize_seq(Some(len))?,
        })
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Object<'a, 'p>, Error> {
        Ok(Object {
            pruner: self,
            map: Map::new(),
            key: None,
        })
    }
    fn serialize_struct(self, _: &'static str, len: usize) -> Result<Object<'a, 'p>, Error> {
        self.serialize_map(Some(len))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Variant<Object<'a, 'p>>, Error> {
        Ok(Variant {
            variant,
            inner: self.variant(variant).serialize_map(Some(len))?,
        })
    }
}

/// `{variant: value}`, as serde_json writes an enum's variant with data.
struct VariantOf<'v, T: ?Sized>(&'static str, &'v T);

impl<T: Serialize + ?Sized> Serialize for VariantOf<'_, T> {
    fn serialize<S: ser::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use ser::SerializeMap;
        let mut m = s.serialize_map(Some(1))?;
        m.serialize_entry(self.0, self.1)?;
        m.end()
    }
}

/// An array: every element where a path ends at it, else only those a path indexes.
struct Seq<'a, 'p> {
    pruner: Pruner<'a, 'p>,
    items: Vec<Value>,
}

impl Seq<'_, '_> {
    fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
        let i = self.items.len();
        let value = if self.pruner.ends_here() {
            whole(v)?
        } else {
            let rest = self.pruner.through(|s| *s == Segment::Index(i));
            if rest.is_empty() {
                Value::Null
            } else {
                v.serialize(Pruner {
                    rest: &rest,
                    all: false,
                })?
            }
        };
        self.items.push(value);
        Ok(())
    }
}

/// The three array-like shapes of serde, each an array of elements.
macro_rules! array_like {
    ($($trait:ident: $method:ident),*) => {
        $(impl ser::$trait for Seq<'_, '_> {
            type Ok = Value;
            type Error = Error;
            fn $method<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
                self.element(v)
            }
            fn end(self) -> Result<Value, Error> {
                Ok(Value::Array(self.items))
            }
        })*
    };
}

array_like!(SerializeSeq: serialize_element, SerializeTuple: serialize_element, SerializeTupleStruct: serialize_field);

/// An object: every entry where a path ends at it, else only those a path goes through.
struct Object<'a, 'p> {
    pruner: Pruner<'a, 'p>,
    map: Map<String, Value>,
    key: Option<String>,
}

impl Object<'_, '_> {
    fn entry<T: Serialize + ?Sized>(&mut self, key: &str, v: &T) -> Result<(), Error> {
        if self.pruner.ends_here() {
            self.map.insert(key.to_string(), whole(v)?);
            return Ok(());
        }
        let rest = self.pruner.through_key(key);
        if !rest.is_empty() {
            self.map.insert(
                key.to_string(),
                v.serialize(Pruner {
                    rest: &rest,
                    all: false,
                })?,
            );
        }
        Ok(())
    }
}

impl ser::SerializeMap for Object<'_, '_> {
    type Ok = Value;
    type Error = Error;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Error> {
        // A key as serde_json writes it: a string, or a number or boolean as text.
        self.key = Some(match whole(key)? {
            Value::String(s) => s,
            Value::Number(n) => n.to_string(),
            Value::Bool(b) => b.to_string(),
            other => return Err(Error(format!("a map key must be a string, not {other}"))),
        });
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
        let key = self
            .key
            .take()
            .ok_or_else(|| Error("a map value without its key".into()))?;
        self.entry(&key, v)
    }
    fn end(self) -> Result<Value, Error> {
        Ok(Value::Object(self.map))
    }
}

impl ser::SerializeStruct for Object<'_, '_> {
    type Ok = Value;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, v: &T) -> Result<(), Error> {
        self.entry(key, v)
    }
    fn end(self) -> Result<Value, Error> {
        Ok(Value::Object(self.map))
    }
}

/// An enum's variant with data: `{variant: inner}`.
struct Variant<I> {
    variant: &'static str,
    inner: I,
}

impl ser::SerializeTupleVariant for Variant<Seq<'_, '_>> {
    type Ok = Value;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
        self.inner.element(v)
    }
    fn end(self) -> Result<Value, Error> {
        let mut m = Map::new();
        m.insert(self.variant.to_string(), Value::Array(self.inner.items));
        Ok(Value::Object(m))
    }
}

impl ser::SerializeStructVariant for Variant<Object<'_, '_>> {
    type Ok = Value;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, v: &T) -> Result<(), Error> {
        self.inner.entry(key, v)
    }
    fn end(self) -> Result<Value, Error> {
        let mut m = Map::new();
        m.insert(self.variant.to_string(), Value::Object(self.inner.map));
        Ok(Value::Object(m))
    }
}
