//! Frame data buffers that live across frames.
//!
//! A [`StreamBuffer`] keeps one GPU buffer and rewrites it each frame with `Queue::write_buffer`
//! (ordered by wgpu before the next submission, after the submissions that read the previous
//! contents). It grows to the next power of two when a frame needs more room and never
//! shrinks, so an animated scene allocates during its first frames and then not at all. Draw
//! calls use the frame's own element counts, so the unused tail is never read; storage
//! buffers are read only up to the counts in the frame uniform.

/// One reusable buffer of a fixed usage.
#[derive(Debug)]
pub struct StreamBuffer {
    label: &'static str,
    usage: wgpu::BufferUsages,
    buffer: Option<wgpu::Buffer>,
    /// Bytes written by the last [`StreamBuffer::write`].
    len: u64,
}

/// Smallest allocation, bytes: a binding must not be empty, and small buffers are cheap.
const MIN_SIZE: u64 = 256;

impl StreamBuffer {
    /// An empty buffer that will be created with `usage` (plus `COPY_DST`) on first write.
    pub fn new(label: &'static str, usage: wgpu::BufferUsages) -> StreamBuffer {
        StreamBuffer {
            label,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            buffer: None,
            len: 0,
        }
    }

    /// Replaces the contents with `bytes` (a multiple of 4 bytes long, as every GPU twin
    /// struct is), growing the buffer when needed. Returns whether it was (re)allocated.
    pub fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) -> bool {
        let need = (bytes.len() as u64).max(MIN_SIZE);
        let grow = self.buffer.as_ref().is_none_or(|b| b.size() < need);
        if grow {
            self.buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: need.next_power_of_two(),
                usage: self.usage,
                mapped_at_creation: false,
            }));
        }
        if !bytes.is_empty() {
            let buffer = self.buffer.as_ref().expect("allocated above");
            queue.write_buffer(buffer, 0, bytes);
        }
        self.len = bytes.len() as u64;
        grow
    }

    /// The buffer (after a first [`StreamBuffer::write`]).
    pub fn buffer(&self) -> &wgpu::Buffer {
        self.buffer
            .as_ref()
            .expect("StreamBuffer::write runs before the buffer is used")
    }

    /// The buffer when the last write was not empty (for vertex buffers: nothing to draw
    /// otherwise).
    pub fn non_empty(&self) -> Option<&wgpu::Buffer> {
        self.buffer.as_ref().filter(|_| self.len > 0)
    }

    /// Allocated size in bytes (0 before the first write).
    pub fn capacity(&self) -> u64 {
        self.buffer.as_ref().map_or(0, |b| b.size())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grows_to_powers_of_two_and_is_reused_when_it_fits() {
        let Some(context) = crate::test_context() else {
            return;
        };
        let (device, queue) = (&context.device, &context.queue);
        let mut b = StreamBuffer::new("test", wgpu::BufferUsages::VERTEX);
        assert!(b.write(device, queue, &[0u8; 16]));
        assert_eq!(b.capacity(), MIN_SIZE);
        assert!(!b.write(device, queue, &[1u8; 200]), "fits: no new buffer");
        assert!(b.write(device, queue, &[2u8; 1000]));
        assert_eq!(b.capacity(), 1024);
        assert!(!b.write(device, queue, &[]), "empty writes keep the buffer");
        assert!(b.non_empty().is_none());
        assert!(!b.write(device, queue, &[3u8; 1024]));
        assert!(b.non_empty().is_some());
    }
}
