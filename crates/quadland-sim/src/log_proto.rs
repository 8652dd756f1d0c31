//! Protobuf encoding of the log's own messages (`quadland.Truth`, …): MCAP
//! `message_encoding = "protobuf"`, schema encoding `"protobuf"` with a
//! `google.protobuf.FileDescriptorSet` as the schema data, which Foxglove and the
//! `mcap-protobuf-support` Python package read.
//!
//! Each message lists its fields once ([`ProtoMessage::FIELDS`]: tag, name, kind); the
//! descriptor, the encoder and the decoder all come from that list, so they cannot
//! disagree. The wire format is written and read with `prost`'s encoding functions and the
//! descriptor is built from `prost-types`. The file is `proto2`, every singular field
//! `optional` (so that a `None` is an absent field and a 0 is a 0) and the arrays
//! `repeated double [packed = true]`.
//!
//! Reading back ([`decode_to_json`]) gives the same JSON values as a JSON log: field names
//! as in the JSON Schema, a missing optional field and a NaN or infinite double as `null`.

use crate::error::{Result, SimError};
use prost::Message as _;
use prost::bytes::Buf;
use prost::encoding::{self, DecodeContext};
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{
    DescriptorProto, FieldDescriptorProto, FieldOptions, FileDescriptorProto, FileDescriptorSet,
};
use serde_json::{Map, Number, Value};

/// The protobuf package of the messages (`quadland.Truth`, …).
pub const PACKAGE: &str = "quadland";

/// How a field is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `f64` → `optional double` (always written).
    Double,
    /// `Option<f64>` → `optional double`, absent for `None`.
    OptDouble,
    /// `bool` → `optional bool`.
    Bool,
    /// `String` → `optional string`.
    Str,
    /// `[f64; N]` → `repeated double`, packed.
    Doubles,
}

/// One field of a message: its tag, its name (the JSON key too) and its kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    /// Protobuf field number.
    pub tag: u32,
    /// Field name.
    pub name: &'static str,
    /// Encoding.
    pub kind: Kind,
}

/// A log message with a protobuf encoding.
pub trait ProtoMessage {
    /// The message's name inside [`PACKAGE`], e.g. `"Truth"`.
    const PROTO_NAME: &'static str;
    /// Its fields, in tag order.
    const FIELDS: &'static [Field];
    /// Appends the encoded message to `buf`.
    fn encode_proto(&self, buf: &mut Vec<u8>);
}

/// Field writers by [`Kind`], used by [`proto_message!`].
pub(crate) mod put {
    use prost::encoding;

    pub(crate) fn double(tag: u32, v: &f64, buf: &mut Vec<u8>) {
        encoding::double::encode(tag, v, buf);
    }

    pub(crate) fn opt_double(tag: u32, v: &Option<f64>, buf: &mut Vec<u8>) {
        if let Some(v) = v {
            encoding::double::encode(tag, v, buf);
        }
    }

    pub(crate) fn bool(tag: u32, v: &bool, buf: &mut Vec<u8>) {
        encoding::bool::encode(tag, v, buf);
    }

    pub(crate) fn string(tag: u32, v: &String, buf: &mut Vec<u8>) {
        encoding::string::encode(tag, v, buf);
    }

    pub(crate) fn doubles(tag: u32, v: &[f64], buf: &mut Vec<u8>) {
        encoding::double::encode_packed(tag, v, buf);
    }
}

/// `proto_message!(Type, "Name", { tag field: Kind, … })`: the [`ProtoMessage`] impl.
macro_rules! proto_message {
    ($ty:ident, $name:literal, { $($tag:literal $field:ident : $kind:ident),* $(,)? }) => {
        impl $crate::log_proto::ProtoMessage for $ty {
            const PROTO_NAME: &'static str = $name;
            const FIELDS: &'static [$crate::log_proto::Field] = &[
                $($crate::log_proto::Field {
                    tag: $tag,
                    name: stringify!($field),
                    kind: $crate::log_proto::Kind::$kind,
                }),*
            ];
            fn encode_proto(&self, buf: &mut Vec<u8>) {
                $(proto_message!(@put $kind, $tag, self.$field, buf);)*
            }
        }
    };
    (@put Double, $tag:literal, $v:expr, $buf:ident) => { $crate::log_proto::put::double($tag, &$v, $buf) };
    (@put OptDouble, $tag:literal, $v:expr, $buf:ident) => { $crate::log_proto::put::opt_double($tag, &$v, $buf) };
    (@put Bool, $tag:literal, $v:expr, $buf:ident) => { $crate::log_proto::put::bool($tag, &$v, $buf) };
    (@put Str, $tag:literal, $v:expr, $buf:ident) => { $crate::log_proto::put::string($tag, &$v, $buf) };
    (@put Doubles, $tag:literal, $v:expr, $buf:ident) => { $crate::log_proto::put::doubles($tag, &$v[..], $buf) };
}
pub(crate) use proto_message;

/// The message's descriptor.
fn descriptor(name: &str, fields: &[Field]) -> DescriptorProto {
    DescriptorProto {
        name: Some(name.to_string()),
        field: fields
            .iter()
            .map(|f| {
                let (ty, label) = match f.kind {
                    Kind::Double | Kind::OptDouble => (Type::Double, Label::Optional),
                    Kind::Bool => (Type::Bool, Label::Optional),
                    Kind::Str => (Type::String, Label::Optional),
                    Kind::Doubles => (Type::Double, Label::Repeated),
                };
                FieldDescriptorProto {
                    name: Some(f.name.to_string()),
                    number: Some(f.tag as i32),
                    label: Some(label as i32),
                    r#type: Some(ty as i32),
                    json_name: Some(f.name.to_string()),
                    options: (f.kind == Kind::Doubles).then(|| FieldOptions {
                        packed: Some(true),
                        ..FieldOptions::default()
                    }),
                    ..FieldDescriptorProto::default()
                }
            })
            .collect(),
        ..DescriptorProto::default()
    }
}

/// The schema data of message `M`: a `FileDescriptorSet` holding one file
/// (`quadland/<Name>.proto`, package [`PACKAGE`]) with the one message, encoded.
pub fn file_descriptor_set<M: ProtoMessage>() -> Vec<u8> {
    FileDescriptorSet {
        file: vec![FileDescriptorProto {
            name: Some(format!("{PACKAGE}/{}.proto", M::PROTO_NAME)),
            package: Some(PACKAGE.to_string()),
            message_type: vec![descriptor(M::PROTO_NAME, M::FIELDS)],
            syntax: Some("proto2".to_string()),
            ..FileDescriptorProto::default()
        }],
    }
    .encode_to_vec()
}

/// A double as JSON: `null` for NaN and infinities, as a JSON log writes them.
fn number(v: f64) -> Value {
    Number::from_f64(v).map_or(Value::Null, Value::Number)
}

/// Decodes one message of the given fields into the JSON object a JSON log would hold.
/// Unknown fields are skipped.
pub fn decode_to_json(fields: &[Field], mut buf: &[u8]) -> Result<Value> {
    let bad = |e: prost::DecodeError| SimError::Log(format!("protobuf message: {e}"));
    let mut obj = Map::new();
    for f in fields {
        let default = match f.kind {
            Kind::Double => number(0.0),
            Kind::OptDouble => Value::Null,
            Kind::Bool => Value::Bool(false),
            Kind::Str => Value::String(String::new()),
            Kind::Doubles => Value::Array(Vec::new()),
        };
        obj.insert(f.name.to_string(), default);
    }
    let ctx = DecodeContext::default();
    while buf.has_remaining() {
        let (tag, wire) = encoding::decode_key(&mut buf).map_err(bad)?;
        let Some(f) = fields.iter().find(|f| f.tag == tag) else {
            encoding::skip_field(wire, tag, &mut buf, ctx.clone()).map_err(bad)?;
            continue;
        };
        let value = match f.kind {
            Kind::Double | Kind::OptDouble => {
                let mut v = 0.0;
                encoding::double::merge(wire, &mut v, &mut buf, ctx.clone()).map_err(bad)?;
                number(v)
            }
            Kind::Bool => {
                let mut v = false;
                encoding::bool::merge(wire, &mut v, &mut buf, ctx.clone()).map_err(bad)?;
                Value::Bool(v)
            }
            Kind::Str => {
                let mut v = String::new();
                encoding::string::merge(wire, &mut v, &mut buf, ctx.clone()).map_err(bad)?;
                Value::String(v)
            }
            Kind::Doubles => {
                let mut v = Vec::new();
                if let Some(Value::Array(old)) = obj.get(f.name) {
                    v.extend(old.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)));
                }
                encoding::double::merge_repeated(wire, &mut v, &mut buf, ctx.clone())
                    .map_err(bad)?;
                Value::Array(v.into_iter().map(number).collect())
            }
        };
        obj.insert(f.name.to_string(), value);
    }
    Ok(Value::Object(obj))
}
