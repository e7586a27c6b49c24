//! ROS 2 messages in CDR (little-endian XCDR1, the encoding of ROS 2's
//! default middleware), written by hand: `std_msgs/msg/Float64MultiArray`
//! for the scalar series and `deltalane_msgs/msg/EpisodeMeta` for the
//! episode's metadata. Both are small and fixed.

/// Schema encoding (ROS 2 `.msg` text with its dependencies appended).
pub(crate) const SCHEMA_ENCODING: &str = "ros2msg";
/// Message encoding.
pub(crate) const MESSAGE_ENCODING: &str = "cdr";

/// Schema name of the scalar-series channels.
pub(crate) const SCALARS_SCHEMA_NAME: &str = "std_msgs/msg/Float64MultiArray";

/// The `.msg` definition and its dependencies, separated as `ros2msg`
/// schemas are (a line of `=` and `MSG: <type>`).
pub(crate) const SCALARS_SCHEMA_TEXT: &str = "\
# An array of 64-bit floats with its layout.
MultiArrayLayout layout
float64[] data
================================================================================
MSG: std_msgs/MultiArrayLayout
MultiArrayDimension[] dim
uint32 data_offset
================================================================================
MSG: std_msgs/MultiArrayDimension
string label
uint32 size
uint32 stride
";

/// Schema name of `/episode/meta`.
pub(crate) const META_SCHEMA_NAME: &str = "deltalane_msgs/msg/EpisodeMeta";

/// The `.msg` definition of `/episode/meta` (see [`super::EpisodeMeta`]).
pub(crate) const META_SCHEMA_TEXT: &str = "\
# What an episode is (deltalane episode log).
string scenario_name
# The scenario's content hash.
string scenario_hash
# Seed of the run's sampler and this episode's sample index.
uint64 seed
uint64 sample
string planner
# The risk bound Delta the plan was made for.
float64 delta
string plan_status
# A JSON document summarising the plan and its certificate (\"null\" if none).
string certificate_summary
# The sampled parameters eta: names and values, in the same order.
string[] eta_names
float64[] eta_values
# Each vehicle obstacle's own Delta_j (empty when all equal delta).
string[] obstacle_delta_names
float64[] obstacle_delta_values
# Nanoseconds since the Unix epoch of simulation time 0: every log time is
# this plus the simulation time.
uint64 time_origin_ns
";

/// Encodes a one-dimensional `Float64MultiArray` whose dimension is named
/// `label`, into `out` (cleared first).
pub(crate) fn float64_multi_array(label: &str, data: &[f64], out: &mut Vec<u8>) {
    let mut w = Cdr::start(out);
    let n = data.len() as u32;
    w.u32(1); // layout.dim: one dimension
    w.string(label);
    w.u32(n); // size
    w.u32(n); // stride
    w.u32(0); // layout.data_offset
    w.f64s(data);
}

/// A CDR message being written into a buffer.
pub(crate) struct Cdr<'a>(&'a mut Vec<u8>);

impl<'a> Cdr<'a> {
    /// Clears `out` and writes the encapsulation header (CDR, little-endian);
    /// alignment counts from after it.
    pub(crate) fn start(out: &'a mut Vec<u8>) -> Self {
        out.clear();
        out.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
        Cdr(out)
    }
    fn align(&mut self, k: usize) {
        while (self.0.len() - 4) % k != 0 {
            self.0.push(0);
        }
    }
    pub(crate) fn u32(&mut self, v: u32) {
        self.align(4);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn u64(&mut self, v: u64) {
        self.align(8);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn f64(&mut self, v: f64) {
        self.align(8);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.0.extend_from_slice(s.as_bytes());
        self.0.push(0);
    }
    pub(crate) fn strings<'s>(&mut self, items: impl ExactSizeIterator<Item = &'s str>) {
        self.u32(items.len() as u32);
        for s in items {
            self.string(s);
        }
    }
    pub(crate) fn f64s(&mut self, values: &[f64]) {
        self.u32(values.len() as u32);
        for &v in values {
            self.f64(v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_matches_cdr_alignment() {
        let mut out = Vec::new();
        float64_multi_array("ab", &[1.5], &mut out);
        // header 4 | dims 4 | len 4 | "ab\0" 3 + pad 1 | size 4 | stride 4 | offset 4 | n 4 | pad 4 | f64 8
        assert_eq!(out.len(), 4 + 4 + 4 + 4 + 4 + 4 + 4 + 4 + 4 + 8);
        assert_eq!(&out[out.len() - 8..], &1.5f64.to_le_bytes());
    }
}
