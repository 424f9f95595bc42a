//! Little-endian byte encoding for checkpoints: a growable writer and a bounds-checked reader
//! whose every short read is an error, never a panic.

/// Appends little-endian values to a buffer.
#[derive(Debug, Default)]
pub struct ByteWriter {
    /// The bytes written so far.
    pub buf: Vec<u8>,
}

impl ByteWriter {
    /// A u8.
    pub fn u8(&mut self, x: u8) {
        self.buf.push(x);
    }
    /// A u32.
    pub fn u32(&mut self, x: u32) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    /// A u64.
    pub fn u64(&mut self, x: u64) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    /// A u128.
    pub fn u128(&mut self, x: u128) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    /// An f64, bit for bit.
    pub fn f64(&mut self, x: f64) {
        self.buf.extend_from_slice(&x.to_bits().to_le_bytes());
    }
    /// Raw bytes with their length.
    pub fn bytes(&mut self, b: &[u8]) {
        self.u64(b.len() as u64);
        self.buf.extend_from_slice(b);
    }
    /// A UTF-8 string with its length.
    pub fn str(&mut self, s: &str) {
        self.bytes(s.as_bytes());
    }
}

/// Reads what [`ByteWriter`] wrote; `Err` names what was being read when the data ran out.
#[derive(Debug)]
pub struct ByteReader<'a> {
    data: &'a [u8],
    pos: usize,
}

/// A short or malformed read: what was expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShortRead(pub String);

impl<'a> ByteReader<'a> {
    /// Reads from the start of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        ByteReader { data, pos: 0 }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], ShortRead> {
        if self.data.len() - self.pos < n {
            return Err(ShortRead(format!("ends inside {what} at byte {}", self.pos)));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    /// A u8.
    pub fn u8(&mut self, what: &str) -> Result<u8, ShortRead> {
        Ok(self.take(1, what)?[0])
    }
    /// A u32.
    pub fn u32(&mut self, what: &str) -> Result<u32, ShortRead> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().expect("4 bytes")))
    }
    /// A u64.
    pub fn u64(&mut self, what: &str) -> Result<u64, ShortRead> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes")))
    }
    /// A u128.
    pub fn u128(&mut self, what: &str) -> Result<u128, ShortRead> {
        Ok(u128::from_le_bytes(self.take(16, what)?.try_into().expect("16 bytes")))
    }
    /// An f64.
    pub fn f64(&mut self, what: &str) -> Result<f64, ShortRead> {
        Ok(f64::from_bits(self.u64(what)?))
    }
    /// A length, checked against what is left (each element at least `min_size` bytes).
    pub fn len(&mut self, what: &str, min_size: usize) -> Result<usize, ShortRead> {
        let n = self.u64(what)?;
        let left = (self.data.len() - self.pos) as u64;
        if n.saturating_mul(min_size.max(1) as u64) > left {
            return Err(ShortRead(format!("{what}: length {n} exceeds the {left} bytes left")));
        }
        Ok(n as usize)
    }
    /// Raw bytes with their length.
    pub fn bytes(&mut self, what: &str) -> Result<&'a [u8], ShortRead> {
        let n = self.len(what, 1)?;
        self.take(n, what)
    }
    /// A UTF-8 string.
    pub fn str(&mut self, what: &str) -> Result<String, ShortRead> {
        let b = self.bytes(what)?;
        String::from_utf8(b.to_vec()).map_err(|_| ShortRead(format!("{what} is not UTF-8")))
    }
    /// Whether everything was read.
    pub fn at_end(&self) -> bool {
        self.pos == self.data.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_short_reads() {
        let mut w = ByteWriter::default();
        w.u8(7);
        w.u32(0xdead_beef);
        w.u64(u64::MAX - 3);
        w.u128(1 << 100);
        w.f64(-0.0);
        w.f64(f64::from_bits(0x7ff8_0000_0000_0001));
        w.str("granclust ε");
        let mut r = ByteReader::new(&w.buf);
        assert_eq!(r.u8("a").unwrap(), 7);
        assert_eq!(r.u32("b").unwrap(), 0xdead_beef);
        assert_eq!(r.u64("c").unwrap(), u64::MAX - 3);
        assert_eq!(r.u128("d").unwrap(), 1 << 100);
        assert_eq!(r.f64("e").unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.f64("f").unwrap().to_bits(), 0x7ff8_0000_0000_0001);
        assert_eq!(r.str("g").unwrap(), "granclust ε");
        assert!(r.at_end());
        let mut r = ByteReader::new(&w.buf[..10]);
        r.u8("a").unwrap();
        r.u32("b").unwrap();
        assert!(r.u64("the counter").unwrap_err().0.contains("the counter"));
        // A huge length in a damaged file is refused before anything is allocated.
        let mut w = ByteWriter::default();
        w.u64(u64::MAX);
        assert!(ByteReader::new(&w.buf).len("particles", 64).is_err());
    }
}
