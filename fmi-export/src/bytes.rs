//! Little-endian byte writer/reader for serialized FMU states (exact bits for f64).
use crate::model::FmuError;

#[derive(Debug, Default, Clone)]
pub struct ByteWriter {
    pub buf: Vec<u8>,
}

impl ByteWriter {
    pub fn f64(&mut self, x: f64) {
        self.buf.extend_from_slice(&x.to_bits().to_le_bytes());
    }
    pub fn f64s(&mut self, xs: &[f64]) {
        xs.iter().for_each(|&x| self.f64(x));
    }
    pub fn u64(&mut self, x: u64) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    pub fn u32(&mut self, x: u32) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    pub fn i32(&mut self, x: i32) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    pub fn bool(&mut self, x: bool) {
        self.buf.push(x as u8);
    }
    pub fn u8(&mut self, x: u8) {
        self.buf.push(x);
    }
    pub fn bytes(&mut self, b: &[u8]) {
        self.u64(b.len() as u64);
        self.buf.extend_from_slice(b);
    }
    pub fn str(&mut self, s: &str) {
        self.bytes(s.as_bytes())
    }
}

pub struct ByteReader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> ByteReader<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        ByteReader { data, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], FmuError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.data.len());
        let end = end.ok_or_else(|| FmuError::new("serialized FMU state is truncated"))?;
        let s = &self.data[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    pub fn f64(&mut self) -> Result<f64, FmuError> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn f64s(&mut self, out: &mut [f64]) -> Result<(), FmuError> {
        for x in out.iter_mut() {
            *x = self.f64()?;
        }
        Ok(())
    }
    pub fn u64(&mut self) -> Result<u64, FmuError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    pub fn u32(&mut self) -> Result<u32, FmuError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    pub fn i32(&mut self) -> Result<i32, FmuError> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    pub fn u8(&mut self) -> Result<u8, FmuError> {
        Ok(self.take(1)?[0])
    }
    pub fn bool(&mut self) -> Result<bool, FmuError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(FmuError::new(format!("serialized FMU state: invalid boolean byte {b}"))),
        }
    }
    pub fn bytes(&mut self) -> Result<&'a [u8], FmuError> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| FmuError::new("serialized FMU state: bad length"))?;
        self.take(n)
    }
    pub fn string(&mut self) -> Result<String, FmuError> {
        String::from_utf8(self.bytes()?.to_vec()).map_err(|_| FmuError::new("serialized FMU state: invalid UTF-8"))
    }
    pub fn is_empty(&self) -> bool {
        self.pos == self.data.len()
    }
}
