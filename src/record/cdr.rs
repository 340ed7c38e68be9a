//! CDR, the wire format of ROS 2 messages (written by [`ros2`](super::ros2), read back
//! by the joint-state reader) (OMG XCDR1, little endian, as rmw writes
//! it): a 4-byte encapsulation header (`00 01 00 00`), then each field in order,
//! every primitive aligned to its own size counted from the end of the header; a
//! string is its byte length + 1 (u32), the bytes and a NUL; a sequence its count
//! (u32), then the elements.

/// A message being encoded.
#[derive(Debug, Clone)]
pub struct Cdr {
    bytes: Vec<u8>,
}

/// The encapsulation header: CDR, little endian.
const HEADER: [u8; 4] = [0, 1, 0, 0];

impl Default for Cdr {
    fn default() -> Self {
        Self::new()
    }
}

impl Cdr {
    /// An empty message (the header only).
    pub fn new() -> Self {
        Self { bytes: HEADER.to_vec() }
    }

    /// Pads with zeros to a multiple of `size` bytes after the header.
    fn align(&mut self, size: usize) {
        let offset = self.bytes.len() - HEADER.len();
        self.bytes.resize(self.bytes.len() + (size - offset % size) % size, 0);
    }

    /// A primitive of N bytes (little endian), aligned to N.
    fn put<const N: usize>(&mut self, bytes: [u8; N]) -> &mut Self {
        self.align(N);
        self.bytes.extend_from_slice(&bytes);
        self
    }

    /// A `bool` or `uint8`.
    pub fn u8(&mut self, v: u8) -> &mut Self {
        self.put([v])
    }

    /// A `uint32`.
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.put(v.to_le_bytes())
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) -> &mut Self {
        self.put(v.to_le_bytes())
    }

    /// A `float32`.
    pub fn f32(&mut self, v: f32) -> &mut Self {
        self.put(v.to_le_bytes())
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.put(v.to_le_bytes())
    }

    /// A `string` (UTF-8, NUL-terminated).
    pub fn string(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32 + 1);
        self.bytes.extend_from_slice(s.as_bytes());
        self.bytes.push(0);
        self
    }

    /// The count of a sequence, before its elements.
    pub fn count(&mut self, n: usize) -> &mut Self {
        self.u32(n as u32)
    }

    /// A `float64[]`.
    pub fn f64s(&mut self, v: &[f64]) -> &mut Self {
        self.count(v.len());
        for &x in v {
            self.f64(x);
        }
        self
    }

    /// The encoded message.
    pub fn finish(self) -> Vec<u8> {
        self.bytes
    }
}

/// A `std_msgs/msg/String` message holding `text`.
pub fn string_message(text: &str) -> Vec<u8> {
    let mut c = Cdr::new();
    c.string(text);
    c.finish()
}

/// A CDR message being decoded (the layout [`Cdr`] writes); each read is `None` past
/// the end or on a bad header.
#[derive(Debug, Clone)]
pub struct CdrReader<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> CdrReader<'a> {
    /// A reader past the encapsulation header, `None` unless it says CDR little endian.
    pub fn new(data: &'a [u8]) -> Option<Self> {
        (data.get(..4)? == HEADER).then_some(Self { data, at: HEADER.len() })
    }

    fn take(&mut self, size: usize, align: usize) -> Option<&'a [u8]> {
        let offset = self.at - HEADER.len();
        self.at += (align - offset % align) % align;
        let bytes = self.data.get(self.at..self.at + size)?;
        self.at += size;
        Some(bytes)
    }

    /// A `uint32`.
    pub fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4, 4)?.try_into().ok()?))
    }

    /// A `float64`.
    pub fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8, 8)?.try_into().ok()?))
    }

    /// A `string`, skipped.
    pub fn skip_string(&mut self) -> Option<()> {
        let n = self.u32()? as usize;
        self.take(n, 1).map(|_| ())
    }

    /// A `float64[]`.
    pub fn f64s(&mut self) -> Option<Vec<f64>> {
        let n = self.u32()? as usize;
        // No more values than bytes left: a corrupt count does not allocate without bound.
        if n > self.data.len().saturating_sub(self.at) / 8 {
            return None;
        }
        (0..n).map(|_| self.f64()).collect()
    }
}
