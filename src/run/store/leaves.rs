//! A serde serializer that walks a result row and hands its leaves, in field order, to a
//! [`Leaves`] sink: the same fields, in the same order, as the row's JSON and its
//! [`ResultRow::columns`](crate::run::row::ResultRow::columns), without building either.
//! The schema is traced with it, and tables are filled with it.

use serde::ser::{self, Serialize};

use super::cell::Cell;

/// Why a row could not be walked.
#[derive(Debug)]
pub struct Error(pub String);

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

/// What receives the leaves of a row.
pub trait Leaves {
    /// The next leaf. A non-finite number comes as a null cell, as in the row's JSON.
    fn leaf(&mut self, cell: Cell) -> Result<(), Error>;
    /// A `None` where the next leaves would be.
    fn none(&mut self) -> Result<(), Error>;
    /// A `Some` begins: the leaves up to the matching [`Leaves::some_end`] are its value.
    fn some_begin(&mut self) {}
    fn some_end(&mut self) {}
    /// How many leaves came so far (for messages).
    fn at(&self) -> usize;
}

/// Walks `row` into `sink`.
pub fn walk<T: Serialize + ?Sized, L: Leaves>(row: &T, sink: &mut L) -> Result<(), Error> {
    row.serialize(&mut Walk(sink))
}

struct Walk<'a, L>(&'a mut L);

impl<L: Leaves> Walk<'_, L> {
    fn whole(&mut self, x: u64) -> Result<(), Error> {
        self.0.leaf(Cell::U64(Some(x)))
    }

    fn unsupported(&self, what: &str) -> Error {
        Error(format!(
            "a result row has no {what} (column {})",
            self.0.at()
        ))
    }
}

impl<L: Leaves> ser::Serializer for &mut Walk<'_, L> {
    type Ok = ();
    type Error = Error;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = ser::Impossible<(), Error>;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = ser::Impossible<(), Error>;

    fn serialize_bool(self, v: bool) -> Result<(), Error> {
        self.0.leaf(Cell::Bool(Some(v)))
    }
    fn serialize_i8(self, v: i8) -> Result<(), Error> {
        self.serialize_i64(v.into())
    }
    fn serialize_i16(self, v: i16) -> Result<(), Error> {
        self.serialize_i64(v.into())
    }
    fn serialize_i32(self, v: i32) -> Result<(), Error> {
        self.serialize_i64(v.into())
    }
    fn serialize_i64(self, v: i64) -> Result<(), Error> {
        let u = u64::try_from(v).map_err(|_| self.unsupported("negative whole number"))?;
        self.whole(u)
    }
    fn serialize_u8(self, v: u8) -> Result<(), Error> {
        self.whole(v.into())
    }
    fn serialize_u16(self, v: u16) -> Result<(), Error> {
        self.whole(v.into())
    }
    fn serialize_u32(self, v: u32) -> Result<(), Error> {
        self.whole(v.into())
    }
    fn serialize_u64(self, v: u64) -> Result<(), Error> {
        self.whole(v)
    }
    fn serialize_f32(self, v: f32) -> Result<(), Error> {
        self.serialize_f64(v.into())
    }
    fn serialize_f64(self, v: f64) -> Result<(), Error> {
        self.0.leaf(Cell::F64(v.is_finite().then_some(v)))
    }
    fn serialize_char(self, v: char) -> Result<(), Error> {
        self.0.leaf(Cell::Str(Some(v.to_string())))
    }
    fn serialize_str(self, v: &str) -> Result<(), Error> {
        self.0.leaf(Cell::Str(Some(v.to_string())))
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), Error> {
        Err(self.unsupported("bytes"))
    }
    fn serialize_none(self) -> Result<(), Error> {
        self.0.none()
    }
    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<(), Error> {
        self.0.some_begin();
        v.serialize(&mut *self)?;
        self.0.some_end();
        Ok(())
    }
    fn serialize_unit(self) -> Result<(), Error> {
        Err(self.unsupported("unit"))
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Error> {
        Err(self.unsupported("unit struct"))
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<(), Error> {
        self.serialize_str(variant)
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Error> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), Error> {
        Err(self.unsupported("enum with data"))
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self, Error> {
        Ok(self)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self, Error> {
        Ok(self)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, Error> {
        Ok(self)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Error> {
        Err(self.unsupported("enum with data"))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self, Error> {
        Ok(self)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Error> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Error> {
        Err(self.unsupported("enum with data"))
    }
}

impl<L: Leaves> ser::SerializeSeq for &mut Walk<'_, L> {
    type Ok = ();
    type Error = Error;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Error> {
        v.serialize(&mut **self)
    }
    fn end(self) -> Result<(), Error> {
        Ok(())
    }
}

impl<L: Leaves> ser::SerializeTuple for &mut Walk<'_, L> {
    type Ok = ();
    type Error = Error;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Error> {
        v.serialize(&mut **self)
    }
    fn end(self) -> Result<(), Error> {
        Ok(())
    }
}

impl<L: Leaves> ser::SerializeTupleStruct for &mut Walk<'_, L> {
    type Ok = ();
    type Error = Error;
    fn serialize_field<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Error> {
        v.serialize(&mut **self)
    }
    fn end(self) -> Result<(), Error> {
        Ok(())
    }
}

impl<L: Leaves> ser::SerializeMap for &mut Walk<'_, L> {
    type Ok = ();
    type Error = Error;
    /// Keys are the column names, which the schema already knows.
    fn serialize_key<T: ?Sized + Serialize>(&mut self, _: &T) -> Result<(), Error> {
        Ok(())
    }
    fn serialize_value<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Error> {
        v.serialize(&mut **self)
    }
    fn end(self) -> Result<(), Error> {
        Ok(())
    }
}

impl<L: Leaves> ser::SerializeStruct for &mut Walk<'_, L> {
    type Ok = ();
    type Error = Error;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Error> {
        v.serialize(&mut **self)
    }
    fn end(self) -> Result<(), Error> {
        Ok(())
    }
}
