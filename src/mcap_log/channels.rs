//! The channel registry: each topic's channel and each kind's schema, added
//! to the file on first use.

use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use foxglove::messages::{FrameTransform, Log, PointCloud, PosesInFrame, SceneUpdate};
use foxglove::Encode;

use super::cdr;
use super::topics::child;
use super::McapLogError;

/// A channel's topic: a fixed one, or `prefix/name` ([`child`]), looked up
/// without building the string once the channel exists.
#[derive(Clone, Copy)]
pub(super) enum Topic<'a> {
    Fixed(&'static str),
    Child(&'static str, &'a str),
}

/// The schema of a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) enum Kind {
    PointCloud,
    Scene,
    Poses,
    Transform,
    Log,
    Scalars,
    Meta,
}

/// The channels and schemas written so far.
#[derive(Default)]
pub(super) struct Channels {
    /// Schema id and message encoding of each kind of message written so far.
    schemas: HashMap<Kind, (u16, String)>,
    channels: HashMap<String, u16>,
    /// Channel ids of `prefix/name` topics, by prefix and then name.
    children: HashMap<&'static str, HashMap<String, u16>>,
}

impl Channels {
    /// The channel of `topic`, added on first use.
    pub(super) fn id(
        &mut self,
        mcap: &mut mcap::Writer<BufWriter<File>>,
        path: &Path,
        topic: Topic,
        kind: Kind,
        what: &'static str,
    ) -> Result<u16, McapLogError> {
        match topic {
            Topic::Fixed(topic) => match self.channels.get(topic) {
                Some(&id) => Ok(id),
                None => self.add(mcap, path, topic, kind, what),
            },
            Topic::Child(prefix, name) => {
                if let Some(&id) = self.children.get(prefix).and_then(|m| m.get(name)) {
                    return Ok(id);
                }
                let full = child(prefix, name);
                let id = match self.channels.get(&full) {
                    Some(&id) => id,
                    None => self.add(mcap, path, &full, kind, what)?,
                };
                self.children
                    .entry(prefix)
                    .or_default()
                    .insert(name.to_string(), id);
                Ok(id)
            }
        }
    }

    fn add(
        &mut self,
        mcap: &mut mcap::Writer<BufWriter<File>>,
        path: &Path,
        topic: &str,
        kind: Kind,
        what: &'static str,
    ) -> Result<u16, McapLogError> {
        let err = |e| McapLogError::Mcap {
            path: path.to_path_buf(),
            what,
            source: e,
        };
        // Encoding a Foxglove schema (its file descriptor set) is not free: once per kind.
        let (schema_id, message_encoding) = match self.schemas.get(&kind).cloned() {
            Some(known) => known,
            None => {
                let (name, encoding, schema, message_encoding) = schema_of(kind);
                let id = mcap.add_schema(&name, &encoding, &schema).map_err(err)?;
                (id, message_encoding)
            }
        };
        let id = mcap
            .add_channel(schema_id, topic, &message_encoding, &Default::default())
            .map_err(err)?;
        self.schemas.insert(kind, (schema_id, message_encoding));
        self.channels.insert(topic.to_string(), id);
        Ok(id)
    }
}

/// Name, encoding and data of the schema of `kind`, and its message encoding.
fn schema_of(kind: Kind) -> (String, String, Vec<u8>, String) {
    match kind {
        Kind::PointCloud => foxglove_schema::<PointCloud>(),
        Kind::Scene => foxglove_schema::<SceneUpdate>(),
        Kind::Poses => foxglove_schema::<PosesInFrame>(),
        Kind::Transform => foxglove_schema::<FrameTransform>(),
        Kind::Log => foxglove_schema::<Log>(),
        Kind::Scalars => ros2_schema(cdr::SCALARS_SCHEMA_NAME, cdr::SCALARS_SCHEMA_TEXT),
        Kind::Meta => ros2_schema(cdr::META_SCHEMA_NAME, cdr::META_SCHEMA_TEXT),
    }
}

/// Name, encoding and data of a Foxglove schema, and its message encoding.
fn foxglove_schema<T: Encode>() -> (String, String, Vec<u8>, String) {
    let s = T::get_schema().expect("Foxglove's well-known types have schemas");
    (
        s.name,
        s.encoding,
        s.data.into_owned(),
        T::get_message_encoding(),
    )
}

/// Name, encoding and data of a ROS 2 `.msg` schema, and its message encoding.
fn ros2_schema(name: &str, text: &str) -> (String, String, Vec<u8>, String) {
    (
        name.into(),
        cdr::SCHEMA_ENCODING.into(),
        text.as_bytes().to_vec(),
        cdr::MESSAGE_ENCODING.into(),
    )
}
