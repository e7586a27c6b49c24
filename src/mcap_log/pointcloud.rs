//! `foxglove.PointCloud` messages in the world frame: `x`, `y` (float64, or
//! float32 for drawings that need no more, [`Cloud::single`]), `z` (float32,
//! always 0: Rerun draws a cloud only when it has all three coordinates),
//! optional per-point float64 fields, then `red`, `green`, `blue`, `alpha`
//! (uint8), packed little-endian.

use foxglove::bytes::Bytes;
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{PackedElementField, PointCloud, Pose, Quaternion, Timestamp, Vector3};
use foxglove::Encode;

use super::FRAME_ID;

/// The encoded part of a cloud shared by every message with the same
/// fields: frame, pose, point stride and field descriptions.
pub(crate) struct Layout {
    bytes: Vec<u8>,
    stride: u32,
}

impl Layout {
    /// The layout of clouds with the extra fields of `cloud`.
    pub(crate) fn of(cloud: &Cloud) -> Self {
        let m = cloud.layout();
        let mut bytes = Vec::new();
        m.encode(&mut bytes).expect("a Vec grows as needed");
        Self {
            bytes,
            stride: m.point_stride,
        }
    }
}

/// A point cloud of uniformly coloured 2-D points with optional extra
/// float64 fields (one value per point each).
pub(crate) struct Cloud<'a> {
    pub points: &'a [[f64; 2]],
    pub rgba: [u8; 4],
    /// `(field name, one value per point)`.
    pub extra: &'a [(&'a str, &'a [f64])],
    /// `x`, `y` as float32 (about 30 µm at 500 m: enough to draw, not to
    /// recover a footprint exactly).
    pub single: bool,
}

impl Cloud<'_> {
    /// The message, stamped `stamp`.
    pub(crate) fn message(&self, stamp: Timestamp) -> PointCloud {
        let mut m = self.layout();
        m.timestamp = Some(stamp);
        m.data = Bytes::from(self.data(m.point_stride));
        m
    }

    /// Appends the encoded message stamped `stamp` to `out`. `layout` is the
    /// [`Layout`] of a cloud with the same extra fields: a protobuf message
    /// followed by another of the same type is their merge, so only the
    /// timestamp and the data are encoded per message.
    pub(crate) fn encode_with(&self, layout: &Layout, stamp: Timestamp, out: &mut Vec<u8>) {
        out.extend_from_slice(&layout.bytes);
        let m = PointCloud {
            timestamp: Some(stamp),
            data: Bytes::from(self.data(layout.stride)),
            ..Default::default()
        };
        m.encode(out).expect("a Vec grows as needed");
    }

    /// The message without timestamp and data: frame, pose, stride and fields.
    pub(crate) fn layout(&self) -> PointCloud {
        let mut fields = Vec::with_capacity(6 + self.extra.len());
        let mut offset = 0u32;
        let mut field = |name: &str, ty: NumericType, size: u32| {
            fields.push(PackedElementField {
                name: name.to_string(),
                offset,
                r#type: ty as i32,
            });
            offset += size;
        };
        let (xy, size) = if self.single {
            (NumericType::Float32, 4)
        } else {
            (NumericType::Float64, 8)
        };
        field("x", xy, size);
        field("y", xy, size);
        field("z", NumericType::Float32, 4);
        for (name, _) in self.extra {
            field(name, NumericType::Float64, 8);
        }
        for c in ["red", "green", "blue", "alpha"] {
            field(c, NumericType::Uint8, 1);
        }
        let stride = offset;
        PointCloud {
            timestamp: None,
            frame_id: FRAME_ID.to_string(),
            pose: Some(Pose {
                position: Some(Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                }),
                orientation: Some(Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                }),
            }),
            point_stride: stride,
            fields,
            data: Bytes::new(),
        }
    }

    /// The packed points: `x`, `y`, `z = 0`, the extra fields, RGBA.
    fn data(&self, stride: u32) -> Vec<u8> {
        let mut data = Vec::with_capacity(stride as usize * self.points.len());
        for (i, p) in self.points.iter().enumerate() {
            if self.single {
                data.extend_from_slice(&(p[0] as f32).to_le_bytes());
                data.extend_from_slice(&(p[1] as f32).to_le_bytes());
            } else {
                data.extend_from_slice(&p[0].to_le_bytes());
                data.extend_from_slice(&p[1].to_le_bytes());
            }
            data.extend_from_slice(&0f32.to_le_bytes());
            for (_, values) in self.extra {
                data.extend_from_slice(&values[i].to_le_bytes());
            }
            data.extend_from_slice(&self.rgba);
        }
        data
    }
}
