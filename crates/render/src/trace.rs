//! GPU-resident traces: append-only point buffers with a min/max level-of-detail pyramid.
//!
//! Level 0 holds the raw samples (trace-local f32, relative to the first sample, the trace's
//! origin). For traces whose x never decreases (time series), level `k ≥ 1` holds, for every block
//! of `4^k` consecutive samples, the block's minimum and maximum sample, both as points in the
//! order they occurred. Drawn as a polyline, a level is the min/max envelope of the signal with
//! the block's vertical extent plus the connections between blocks. The CPU keeps only each
//! level's current (partial) block, never the history: appending writes the new samples and the
//! touched blocks at the buffers' tails, and a full buffer grows by a GPU copy.
//!
//! No buffer grows beyond the device's `max_buffer_size` (wgpu's only limit on a vertex buffer's
//! size; 256 MiB under WebGL2's defaults, i.e. 32 Mi points): a trace holds at most
//! [`TraceSet::max_len`] samples, and an append that would pass it stores the samples that fit
//! and drops the rest, reporting them in [`AppendStats::points_dropped`]. It never panics and
//! never makes wgpu raise a validation error. [`TraceSet::clear`] makes room again.

use std::ops::Range;

/// Number of LOD levels above the raw samples: the coarsest block holds `4^LOD_LEVELS` samples.
pub const LOD_LEVELS: usize = 11;
/// log2 of the block growth factor between consecutive levels (4).
const LOD_SHIFT: u32 = 2;
/// The CPU keeps the x of every `X_INDEX_STRIDE`-th sample to find the visible index range.
const X_INDEX_STRIDE: u64 = 256;
const POINT_BYTES: u64 = 8;
const MIN_CAPACITY: u64 = 64;

/// Handle of a GPU-resident trace, created by [`crate::Renderer::create_trace`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct TraceId(pub(crate) u32);

/// What one append did, to show that history is never uploaded again.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct AppendStats {
    /// Bytes written from the CPU into the raw sample buffer: always `new_points * 8`.
    pub raw_bytes_written: u64,
    /// Bytes written from the CPU into the LOD levels: the blocks the new samples touched,
    /// `≈ new_points * 16 / 3 + 16 * LOD_LEVELS` at most, independent of the trace's length.
    pub lod_bytes_written: u64,
    /// Bytes moved GPU-to-GPU because a buffer grew.
    pub gpu_bytes_copied: u64,
    /// Number of buffers that grew.
    pub buffers_grown: u32,
    /// Samples not stored (neither uploaded nor drawn) because the trace reached
    /// [`TraceSet::max_len`]: the tail of the append.
    pub points_dropped: u64,
}

/// Running totals over all appends, see [`AppendStats`].
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct TraceStats {
    pub raw_bytes_written: u64,
    pub lod_bytes_written: u64,
    pub gpu_bytes_copied: u64,
    pub buffers_grown: u64,
    pub points_dropped: u64,
}

/// An append-only vertex buffer of `[f32; 2]` points.
pub(crate) struct PointBuffer {
    pub(crate) buffer: wgpu::Buffer,
    capacity: u64,
    /// The device's `max_buffer_size` in points: the capacity never exceeds it.
    max_capacity: u64,
    pub(crate) len: u64,
}

impl PointBuffer {
    fn new(device: &wgpu::Device, capacity: u64, max_capacity: u64) -> Self {
        let capacity = capacity.max(MIN_CAPACITY).min(max_capacity);
        Self {
            buffer: create_point_buffer(device, capacity),
            capacity,
            max_capacity,
            len: 0,
        }
    }

    /// Makes room for `needed` points (at most `max_capacity`), copying the current contents on
    /// the GPU.
    fn reserve(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        needed: u64,
    ) -> Option<u64> {
        if needed <= self.capacity {
            return None;
        }
        debug_assert!(
            needed <= self.max_capacity,
            "{needed} > {}",
            self.max_capacity
        );
        let capacity = needed
            .max(self.capacity * 2)
            .next_power_of_two()
            .min(self.max_capacity)
            .max(needed);
        let buffer = create_point_buffer(device, capacity);
        let copied = self.len * POINT_BYTES;
        if copied > 0 {
            encoder.copy_buffer_to_buffer(&self.buffer, 0, &buffer, 0, copied);
        }
        self.buffer = buffer;
        self.capacity = capacity;
        Some(copied)
    }
}

fn create_point_buffer(device: &wgpu::Device, capacity: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("brazo-render trace points"),
        size: capacity * POINT_BYTES,
        usage: wgpu::BufferUsages::VERTEX
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

#[derive(Clone, Copy)]
struct Extreme {
    point: [f32; 2],
    index: u64,
}

/// The current, possibly partial, block of one LOD level.
#[derive(Clone, Copy)]
struct Block {
    index: u64,
    min: Extreme,
    max: Extreme,
}

impl Block {
    fn points(&self) -> [[f32; 2]; 2] {
        if self.min.index <= self.max.index {
            [self.min.point, self.max.point]
        } else {
            [self.max.point, self.min.point]
        }
    }
}

pub(crate) struct Trace {
    /// World coordinates of the first sample; stored points are relative to it.
    pub(crate) origin: [f32; 2],
    pub(crate) len: u64,
    /// Level 0: raw samples; level k: two points per block of 4^k samples.
    pub(crate) levels: Vec<PointBuffer>,
    blocks: [Option<Block>; LOD_LEVELS],
    /// False once a sample's x is below its predecessor's: the LOD is then abandoned.
    pub(crate) monotonic: bool,
    last_x: f32,
    /// Trace-local x of samples 0, 256, 512, ...
    x_index: Vec<f32>,
    /// Most samples the trace holds, see [`max_len_for`].
    max_len: u64,
}

/// Most samples a trace can hold when no buffer may exceed `max_points` points: the raw level
/// holds every sample, level 1 (the largest LOD level) `2 ⌈n / 4⌉` points.
fn max_len_for(max_points: u64) -> u64 {
    if max_points < 2 {
        return 0;
    }
    // 2 ((n - 1) >> 2) + 2 <= max_points  <=>  n <= 4 ((max_points - 2) / 2 + 1).
    max_points.min(4 * ((max_points - 2) / 2 + 1))
}

/// What to draw of one trace in one view: a point range of one level.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct TraceSpan {
    pub(crate) level: usize,
    pub(crate) points: Range<u64>,
}

impl Trace {
    fn new(device: &wgpu::Device, capacity_hint: u64) -> Self {
        let max_points = device.limits().max_buffer_size / POINT_BYTES;
        let max_len = max_len_for(max_points);
        let capacity_hint = capacity_hint.min(max_len);
        let mut levels = Vec::with_capacity(LOD_LEVELS + 1);
        levels.push(PointBuffer::new(device, capacity_hint, max_points));
        for k in 1..=LOD_LEVELS {
            levels.push(PointBuffer::new(
                device,
                2 * (capacity_hint >> (LOD_SHIFT * k as u32)) + 2,
                max_points,
            ));
        }
        Self {
            origin: [0.0, 0.0],
            len: 0,
            levels,
            blocks: [None; LOD_LEVELS],
            monotonic: true,
            last_x: f32::NEG_INFINITY,
            x_index: Vec::new(),
            max_len,
        }
    }

    fn clear(&mut self) {
        self.len = 0;
        for level in &mut self.levels {
            level.len = 0;
        }
        self.blocks = [None; LOD_LEVELS];
        self.monotonic = true;
        self.last_x = f32::NEG_INFINITY;
        self.x_index.clear();
    }

    fn append(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        samples: &[[f32; 2]],
    ) -> AppendStats {
        let mut stats = AppendStats::default();
        // Whatever would make a buffer pass the device's `max_buffer_size` is dropped.
        let room = usize::try_from(self.max_len.saturating_sub(self.len)).unwrap_or(usize::MAX);
        let samples = if samples.len() > room {
            stats.points_dropped = (samples.len() - room) as u64;
            &samples[..room]
        } else {
            samples
        };
        if samples.is_empty() {
            return stats;
        }
        if self.len == 0 {
            self.origin = samples[0];
        }
        let first_raw = self.len;
        let local: Vec<[f32; 2]> = samples
            .iter()
            .map(|p| [p[0] - self.origin[0], p[1] - self.origin[1]])
            .collect();

        // LOD: collect, per level, the blocks touched by the new samples.
        let mut lod_writes: Vec<(usize, u64, Vec<[f32; 2]>)> = Vec::new();
        if self.monotonic {
            if local.windows(2).any(|w| w[1][0] < w[0][0]) || local[0][0] < self.last_x {
                self.monotonic = false;
            } else {
                lod_writes = self.update_blocks(first_raw, &local);
            }
        }
        for (i, p) in local.iter().enumerate() {
            let index = first_raw + i as u64;
            if index.is_multiple_of(X_INDEX_STRIDE) {
                self.x_index.push(p[0]);
            }
        }
        self.last_x = local[local.len() - 1][0];
        self.len += local.len() as u64;

        // Grow (GPU copies) before any write, in a submission of its own: queued writes run at
        // the start of the next submission, i.e. after these copies.
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("brazo-render trace grow"),
        });
        let mut grew = false;
        let raw_end = self.len;
        if let Some(copied) = self.levels[0].reserve(device, &mut encoder, raw_end) {
            stats.gpu_bytes_copied += copied;
            stats.buffers_grown += 1;
            grew = true;
        }
        for (level, start, points) in &lod_writes {
            let end = start + points.len() as u64;
            if let Some(copied) = self.levels[*level].reserve(device, &mut encoder, end) {
                stats.gpu_bytes_copied += copied;
                stats.buffers_grown += 1;
                grew = true;
            }
        }
        if grew {
            queue.submit(Some(encoder.finish()));
        }

        queue.write_buffer(
            &self.levels[0].buffer,
            first_raw * POINT_BYTES,
            bytemuck::cast_slice(&local),
        );
        self.levels[0].len = raw_end;
        stats.raw_bytes_written = local.len() as u64 * POINT_BYTES;
        for (level, start, points) in lod_writes {
            let buf = &mut self.levels[level];
            queue.write_buffer(
                &buf.buffer,
                start * POINT_BYTES,
                bytemuck::cast_slice(&points),
            );
            buf.len = start + points.len() as u64;
            stats.lod_bytes_written += points.len() as u64 * POINT_BYTES;
        }
        stats
    }

    /// Folds the new samples into every level's blocks; returns `(level, first point, points)`
    /// covering each level's touched blocks (completed ones and the new partial one).
    fn update_blocks(
        &mut self,
        first_raw: u64,
        local: &[[f32; 2]],
    ) -> Vec<(usize, u64, Vec<[f32; 2]>)> {
        let mut writes = Vec::with_capacity(LOD_LEVELS);
        for k in 0..LOD_LEVELS {
            let shift = LOD_SHIFT * (k as u32 + 1);
            let first_block = first_raw >> shift;
            let last_block = (first_raw + local.len() as u64 - 1) >> shift;
            let mut points = Vec::with_capacity(2 * (last_block - first_block + 1) as usize);
            let mut block = self.blocks[k];
            for (i, p) in local.iter().enumerate() {
                let index = first_raw + i as u64;
                let b = index >> shift;
                let e = Extreme { point: *p, index };
                match &mut block {
                    Some(cur) if cur.index == b => {
                        if p[1] < cur.min.point[1] {
                            cur.min = e;
                        }
                        if p[1] > cur.max.point[1] {
                            cur.max = e;
                        }
                    }
                    _ => {
                        if let Some(done) = block {
                            if done.index >= first_block {
                                points.extend_from_slice(&done.points());
                            }
                        }
                        block = Some(Block {
                            index: b,
                            min: e,
                            max: e,
                        });
                    }
                }
            }
            if let Some(cur) = block {
                points.extend_from_slice(&cur.points());
            }
            self.blocks[k] = block;
            writes.push((k + 1, 2 * first_block, points));
        }
        writes
    }

    /// Chooses the level and point range to draw for the trace-local x range `[x0, x1]` spread
    /// over `px_per_x` pixels per trace-local x unit.
    pub(crate) fn span(&self, x0: f64, x1: f64, px_per_x: f64) -> Option<TraceSpan> {
        if self.len < 2 {
            return None;
        }
        if !self.monotonic {
            return Some(TraceSpan {
                level: 0,
                points: 0..self.len,
            });
        }
        let (x0, x1) = (x0.min(x1), x0.max(x1));
        // Visible sample range, to within X_INDEX_STRIDE samples on either side.
        let c0 = self
            .x_index
            .partition_point(|&x| f64::from(x) <= x0)
            .saturating_sub(1) as u64;
        let c1 = self.x_index.partition_point(|&x| f64::from(x) < x1) as u64;
        let i0 = (c0 * X_INDEX_STRIDE).min(self.len - 1);
        let i1 = (c1 * X_INDEX_STRIDE + 1).min(self.len);
        if i1 <= i0 + 1 {
            return None;
        }
        let first_x = f64::from(self.x_index[0]);
        let span_x = (x1.min(f64::from(self.last_x)) - x0.max(first_x)).max(0.0);
        let span_px = (span_x * px_per_x.abs()).max(1.0);
        let samples_per_px = (i1 - i0) as f64 / span_px;
        // Coarsest level whose block (4^k samples) is at most one pixel column wide.
        let mut level = 0;
        while level < LOD_LEVELS
            && (1u64 << (LOD_SHIFT * (level as u32 + 1))) as f64 <= samples_per_px
        {
            level += 1;
        }
        if level == 0 {
            return Some(TraceSpan {
                level,
                points: i0..i1,
            });
        }
        let shift = LOD_SHIFT * level as u32;
        let len = self.levels[level].len;
        let p0 = (2 * (i0 >> shift)).min(len);
        let p1 = (2 * ((i1 - 1) >> shift) + 2).min(len);
        (p1 >= p0 + 2).then_some(TraceSpan {
            level,
            points: p0..p1,
        })
    }
}

/// All traces of a renderer, with running upload statistics.
#[derive(Default)]
pub struct TraceSet {
    pub(crate) traces: Vec<Trace>,
    stats: TraceStats,
}

impl TraceSet {
    /// A new, empty trace; `capacity_hint` points are allocated up front.
    pub fn create(&mut self, device: &wgpu::Device, capacity_hint: usize) -> TraceId {
        let id = TraceId(self.traces.len() as u32);
        self.traces.push(Trace::new(device, capacity_hint as u64));
        id
    }

    /// Appends samples (world coordinates) at the end of the trace; only these are uploaded.
    ///
    /// Samples beyond [`Self::max_len`] are dropped, not stored: see
    /// [`AppendStats::points_dropped`].
    ///
    /// # Panics
    /// If `id` was not created by this set.
    pub fn append(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        id: TraceId,
        samples: &[[f32; 2]],
    ) -> AppendStats {
        let stats = self.traces[id.0 as usize].append(device, queue, samples);
        self.stats.raw_bytes_written += stats.raw_bytes_written;
        self.stats.lod_bytes_written += stats.lod_bytes_written;
        self.stats.gpu_bytes_copied += stats.gpu_bytes_copied;
        self.stats.buffers_grown += u64::from(stats.buffers_grown);
        self.stats.points_dropped += stats.points_dropped;
        stats
    }

    /// Forgets all samples, keeping the GPU buffers for reuse.
    ///
    /// # Panics
    /// If `id` was not created by this set.
    pub fn clear(&mut self, id: TraceId) {
        self.traces[id.0 as usize].clear();
    }

    /// Number of samples in the trace (0 for an unknown id).
    pub fn len(&self, id: TraceId) -> usize {
        self.traces.get(id.0 as usize).map_or(0, |t| t.len as usize)
    }

    /// Most samples the trace can hold: its buffers stay within the device's `max_buffer_size`
    /// (0 for an unknown id).
    pub fn max_len(&self, id: TraceId) -> usize {
        self.traces
            .get(id.0 as usize)
            .map_or(0, |t| usize::try_from(t.max_len).unwrap_or(usize::MAX))
    }

    /// True when the trace has no samples.
    pub fn is_empty(&self, id: TraceId) -> bool {
        self.len(id) == 0
    }

    /// Whether the trace's x never decreased, so that its LOD pyramid is used.
    pub fn is_monotonic(&self, id: TraceId) -> bool {
        self.traces.get(id.0 as usize).is_some_and(|t| t.monotonic)
    }

    /// Running totals of bytes uploaded and copied.
    pub fn stats(&self) -> TraceStats {
        self.stats
    }

    pub(crate) fn get(&self, id: TraceId) -> Option<&Trace> {
        self.traces.get(id.0 as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_len_keeps_every_level_within_the_limit() {
        for max_points in (0..200).chain([1 << 20, (256 << 20) / POINT_BYTES, u64::MAX / 8]) {
            let n = max_len_for(max_points);
            assert!(n <= max_points, "{max_points}");
            if n > 0 {
                assert!(2 * ((n - 1) >> LOD_SHIFT) + 2 <= max_points, "{max_points}");
            }
            if max_points >= 4 {
                assert_eq!(n, max_points);
            }
        }
    }
}
