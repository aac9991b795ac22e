//! The GPU copies of the triangle meshes scenes draw ([`crate::Mesh3d`]: a URDF visual's STL
//! file): uploaded once per distinct [`Triangles`] `Arc`, kept while some scene holds it, and
//! dropped on the first frame after no one else does.

use std::collections::HashMap;
use std::sync::Arc;

use glam::Vec3;

use crate::scene3d::{MeshVertex, Triangles};

/// One uploaded mesh: its triangles (held, so that the key stays the address of a live `Arc`),
/// its vertex buffer (three vertices a triangle, each with the triangle's normal) and their count.
struct Entry {
    keep: Arc<[[[f32; 3]; 3]]>,
    buffer: wgpu::Buffer,
    vertex_count: u32,
}

/// The meshes on the GPU, keyed by the address of their triangles.
#[derive(Default)]
pub(crate) struct FileMeshes {
    entries: HashMap<usize, Entry>,
}

/// The key of `t`: the address of its triangles.
pub(crate) fn key(t: &Triangles) -> usize {
    Arc::as_ptr(&t.0).cast::<u8>() as usize
}

impl FileMeshes {
    /// Uploads those of `meshes` not yet on the GPU (those whose vertices would not fit a buffer
    /// of `max_buffer_bytes`, or that have no triangle of non-zero area, are left out: `get`
    /// then answers `None`), and drops the entries no scene holds any more.
    pub(crate) fn prepare<'a>(
        &mut self,
        device: &wgpu::Device,
        max_buffer_bytes: u64,
        meshes: impl IntoIterator<Item = &'a Triangles>,
    ) {
        self.entries.retain(|_, e| Arc::strong_count(&e.keep) > 1);
        for t in meshes {
            let k = key(t);
            if self.entries.contains_key(&k) {
                continue;
            }
            let bytes = t.0.len() as u64 * 3 * size_of::<MeshVertex>() as u64;
            if bytes > max_buffer_bytes || bytes > u64::from(u32::MAX) {
                continue;
            }
            let vertices = vertices(&t.0);
            if vertices.is_empty() {
                continue;
            }
            use wgpu::util::DeviceExt;
            let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("brazo-render scene3d file mesh"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            });
            let entry = Entry {
                keep: t.0.clone(),
                buffer,
                vertex_count: vertices.len() as u32,
            };
            self.entries.insert(k, entry);
        }
    }

    /// The vertex buffer of the mesh of key `k` and its vertex count, once uploaded.
    pub(crate) fn get(&self, k: usize) -> Option<(&wgpu::Buffer, u32)> {
        self.entries.get(&k).map(|e| (&e.buffer, e.vertex_count))
    }
}

/// Three vertices a triangle, each with the triangle's unnormalised normal `(b − a) × (c − a)`
/// (the shader carries it to the world and normalises it there); triangles of zero area, or
/// with a non-finite corner, are left out.
pub(crate) fn vertices(triangles: &[[[f32; 3]; 3]]) -> Vec<MeshVertex> {
    let mut out = Vec::with_capacity(triangles.len() * 3);
    for t in triangles {
        let [a, b, c] = t.map(Vec3::from);
        let n = (b - a).cross(c - a);
        if !(a.is_finite() && b.is_finite() && c.is_finite()) || n.length_squared() <= 0.0 {
            continue;
        }
        let n = n.normalize_or_zero();
        if n == Vec3::ZERO {
            continue;
        }
        for p in [a, b, c] {
            out.push(MeshVertex {
                position: p.into(),
                normal: n.into(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertices_carry_their_triangles_normal_and_skip_degenerate_ones() {
        let tris = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            // Zero area: a repeated corner.
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
            [[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]],
            // Clockwise seen from +z: its normal is −z.
            [[0.0, 0.0, 1.0], [0.0, 2.0, 1.0], [2.0, 0.0, 1.0]],
        ];
        let v = vertices(&tris);
        assert_eq!(v.len(), 6);
        assert!(v[..3].iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
        assert!(v[3..].iter().all(|v| v.normal == [0.0, 0.0, -1.0]));
        assert_eq!(v[4].position, [0.0, 2.0, 1.0]);
    }
}
