//! ROS 2 `std_msgs/msg/Float64MultiArray` in CDR (little-endian XCDR1, the
//! encoding of ROS 2's default middleware), written by hand: the message is
//! small and fixed.

/// Schema name of the scalar-series channels.
pub(crate) const SCHEMA_NAME: &str = "std_msgs/msg/Float64MultiArray";
/// Schema encoding (ROS 2 `.msg` text with its dependencies appended).
pub(crate) const SCHEMA_ENCODING: &str = "ros2msg";
/// Message encoding.
pub(crate) const MESSAGE_ENCODING: &str = "cdr";

/// The `.msg` definition and its dependencies, separated as `ros2msg`
/// schemas are (a line of `=` and `MSG: <type>`).
pub(crate) const SCHEMA_TEXT: &str = "\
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

/// Encodes a one-dimensional `Float64MultiArray` whose dimension is named
/// `label`, into `out` (cleared first).
pub(crate) fn float64_multi_array(label: &str, data: &[f64], out: &mut Vec<u8>) {
    out.clear();
    // Encapsulation header: CDR, little-endian; alignment counts from after it.
    out.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    let mut w = Cdr(out);
    let n = data.len() as u32;
    w.u32(1); // layout.dim: one dimension
    w.string(label);
    w.u32(n); // size
    w.u32(n); // stride
    w.u32(0); // layout.data_offset
    w.u32(n);
    for &v in data {
        w.f64(v);
    }
}

struct Cdr<'a>(&'a mut Vec<u8>);

impl Cdr<'_> {
    fn align(&mut self, k: usize) {
        while (self.0.len() - 4) % k != 0 {
            self.0.push(0);
        }
    }
    fn u32(&mut self, v: u32) {
        self.align(4);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.align(8);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.0.extend_from_slice(s.as_bytes());
        self.0.push(0);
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
