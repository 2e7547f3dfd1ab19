//! glTF accessors, checked against their buffer views and buffers before a byte is read.
//!
//! [`Layout::of`] checks an accessor's declaration alone: its type, its buffer view, and that
//! `byteOffset + stride * (count - 1) + element size` fits in the view and the view in its
//! buffer's declared `byteLength` (every sum in `u128`, so no count overflows). The buffers'
//! declared lengths are checked against the bytes actually present before any accessor is
//! read, so [`Layout::read`] never reads out of bounds and never allocates more than the bytes
//! behind it can fill (or, for a sparse accessor without a buffer view, whose elements are
//! zeros, more than [`Limits::zeros`] allows).

use super::Ctx;
use crate::error::{ErrorKind, LoadError};
use gltf::json;
use json::accessor::{ComponentType, Type};
use json::validation::Checked;

/// Where a run of elements is: a buffer, the offset of the first element in it, and the
/// distance between elements.
#[derive(Debug, Clone, Copy)]
pub(super) struct Span {
    pub buffer: usize,
    pub offset: usize,
    pub stride: usize,
}

/// The substitutions of a sparse accessor.
#[derive(Debug, Clone, Copy)]
struct Sparse {
    count: usize,
    index_type: ComponentType,
    indices: Span,
    values: Span,
}

/// An accessor whose declaration has been checked.
#[derive(Debug, Clone, Copy)]
pub(super) struct Layout {
    /// Its index in `accessors`, for messages.
    pub index: usize,
    pub count: usize,
    pub components: usize,
    pub component_type: ComponentType,
    pub normalized: bool,
    dense: Option<Span>,
    sparse: Option<Sparse>,
}

/// Decodes one component at the start of a slice.
type Decode<T> = fn(&[u8]) -> T;

fn bytes<const N: usize>(b: &[u8]) -> [u8; N] {
    let mut out = [0; N];
    out.copy_from_slice(&b[..N]);
    out
}

/// How a float attribute component is decoded: floats as they are, normalized integers to
/// `[0, 1]` or `[-1, 1]` as the glTF spec says, other integers as their values
/// (`KHR_mesh_quantization`).
pub(super) fn float_decoder(ty: ComponentType, normalized: bool) -> Decode<f32> {
    use ComponentType::*;
    match (ty, normalized) {
        (F32, _) => |b| f32::from_le_bytes(bytes(b)),
        (U8, true) => |b| f32::from(b[0]) / 255.0,
        (I8, true) => |b| (f32::from(b[0] as i8) / 127.0).max(-1.0),
        (U16, true) => |b| f32::from(u16::from_le_bytes(bytes(b))) / 65535.0,
        (I16, true) => |b| (f32::from(i16::from_le_bytes(bytes(b))) / 32767.0).max(-1.0),
        (U32, true) => |b| (f64::from(u32::from_le_bytes(bytes(b))) / f64::from(u32::MAX)) as f32,
        (U8, false) => |b| f32::from(b[0]),
        (I8, false) => |b| f32::from(b[0] as i8),
        (U16, false) => |b| f32::from(u16::from_le_bytes(bytes(b))),
        (I16, false) => |b| f32::from(i16::from_le_bytes(bytes(b))),
        (U32, false) => |b| u32::from_le_bytes(bytes(b)) as f32,
    }
}

/// How an index component is decoded (`None` for the types indices may not have).
pub(super) fn index_decoder(ty: ComponentType) -> Option<Decode<u32>> {
    match ty {
        ComponentType::U8 => Some(|b| u32::from(b[0])),
        ComponentType::U16 => Some(|b| u32::from(u16::from_le_bytes(bytes(b)))),
        ComponentType::U32 => Some(|b| u32::from_le_bytes(bytes(b))),
        _ => None,
    }
}

fn components(ty: Type) -> usize {
    match ty {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

/// The accessor type's name as glTF spells it.
pub(super) fn type_name(ty: Type) -> &'static str {
    match ty {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

impl Layout {
    /// Checks accessor `index`, which `user` (a JSON path) names, of one of `types`.
    pub fn of(ctx: &Ctx, user: &str, index: usize, types: &[Type]) -> Result<Layout, LoadError> {
        let root = ctx.root;
        let Some(a) = root.accessors.get(index) else {
            return Err(ctx.invalid(format!(
                "{user}: accessor {index} does not exist (the file has {})",
                root.accessors.len()
            )));
        };
        let me = format!("accessors[{index}]");
        let Checked::Valid(json::accessor::GenericComponentType(component_type)) = a.component_type
        else {
            return Err(ctx.invalid(format!("{me}.componentType is not a glTF component type")));
        };
        let Checked::Valid(ty) = a.type_ else {
            return Err(ctx.invalid(format!("{me}.type is not a glTF accessor type")));
        };
        if !types.contains(&ty) {
            let wanted: Vec<&str> = types.iter().map(|&t| type_name(t)).collect();
            return Err(ctx.invalid(format!(
                "{user}: accessor {index} is {} but must be {}",
                type_name(ty),
                wanted.join(" or ")
            )));
        }
        let components = components(ty);
        let size = component_type.size();
        let element = (components * size) as u128;
        let count = u128::from(a.count.0);
        let dense = match a.buffer_view {
            Some(view) => {
                let offset = a.byte_offset.map_or(0, |o| u128::from(o.0));
                Some(ctx.span(&me, view.value(), offset, count, element, true)?)
            }
            None if a.sparse.is_none() => {
                return Err(ctx.invalid(format!("{me} has neither a bufferView nor sparse values")));
            }
            None => {
                // Zeros but for the substitutions: nothing in the file bounds the count.
                let bytes = count * element;
                if bytes > ctx.limits.zeros as u128 {
                    return Err(ctx.invalid(format!(
                        "{me}: count {count} without a bufferView makes {bytes} bytes of zeros; \
                         litpipe allows at most {} for a file of this size",
                        ctx.limits.zeros
                    )));
                }
                None
            }
        };
        let sparse = match &a.sparse {
            None => None,
            Some(s) => {
                let me = format!("{me}.sparse");
                let n = u128::from(s.count.0);
                if n > count {
                    return Err(ctx.invalid(format!(
                        "{me}: count {n} is more than the accessor's count {count}"
                    )));
                }
                let Checked::Valid(json::accessor::IndexComponentType(index_type)) =
                    s.indices.component_type
                else {
                    return Err(ctx.invalid(format!(
                        "{me}.indices.componentType is not an index component type"
                    )));
                };
                let isize = index_type.size() as u128;
                let indices = ctx.span(
                    &format!("{me}.indices"),
                    s.indices.buffer_view.value(),
                    u128::from(s.indices.byte_offset.0),
                    n,
                    isize,
                    false,
                )?;
                let values = ctx.span(
                    &format!("{me}.values"),
                    s.values.buffer_view.value(),
                    u128::from(s.values.byte_offset.0),
                    n,
                    element,
                    false,
                )?;
                Some(Sparse {
                    count: n as usize,
                    index_type,
                    indices,
                    values,
                })
            }
        };
        Ok(Layout {
            index,
            count: count as usize,
            components,
            component_type,
            normalized: a.normalized,
            dense,
            sparse,
        })
    }

    /// The buffers this accessor reads.
    pub fn buffers(&self) -> impl Iterator<Item = usize> + '_ {
        self.dense.iter().map(|s| s.buffer).chain(
            self.sparse
                .iter()
                .flat_map(|s| [s.indices.buffer, s.values.buffer]),
        )
    }

    /// Every element's first `N` components (the rest are dropped, missing ones are `zero`),
    /// decoded by `decode`, with the sparse substitutions made. `buffers` are the file's
    /// buffers, already checked against their declared lengths.
    pub fn read<T: Copy, const N: usize>(
        &self,
        ctx: &Ctx,
        buffers: &[&[u8]],
        decode: Decode<T>,
        zero: T,
    ) -> Result<Vec<[T; N]>, LoadError> {
        let size = self.component_type.size();
        let element = self.components * size;
        let n = N.min(self.components);
        let gather = |out: &mut [T; N], bytes: &[u8]| {
            for (c, o) in out.iter_mut().take(n).enumerate() {
                *o = decode(&bytes[c * size..]);
            }
        };
        let mut out = vec![[zero; N]; self.count];
        if let Some(span) = self.dense {
            let data = region(ctx, buffers, span, self.count, element)?;
            for (k, value) in out.iter_mut().enumerate() {
                let at = k * span.stride;
                gather(value, &data[at..at + element]);
            }
        }
        if let Some(s) = self.sparse {
            let isize = s.index_type.size();
            let indices = region(ctx, buffers, s.indices, s.count, isize)?;
            let values = region(ctx, buffers, s.values, s.count, element)?;
            let decode_index = index_decoder(s.index_type).unwrap_or(|_| u32::MAX);
            for k in 0..s.count {
                let i = decode_index(&indices[k * isize..]) as usize;
                let Some(value) = out.get_mut(i) else {
                    return Err(ctx.invalid(format!(
                        "accessors[{}].sparse: index {i} (substitution {k}) is out of range: \
                         the accessor has {} elements",
                        self.index, self.count
                    )));
                };
                gather(value, &values[k * element..(k + 1) * element]);
            }
        }
        Ok(out)
    }

    /// Calls `f` on every element of [`Layout::read`], in order, with its index: a dense
    /// accessor is decoded straight from its buffer, without a copy of its elements; a sparse
    /// one is read whole first. Stops at `f`'s first error.
    pub fn for_each<T: Copy, const N: usize>(
        &self,
        ctx: &Ctx,
        buffers: &[&[u8]],
        decode: Decode<T>,
        zero: T,
        mut f: impl FnMut(usize, [T; N]) -> Result<(), LoadError>,
    ) -> Result<(), LoadError> {
        if self.sparse.is_some() {
            let all = self.read::<T, N>(ctx, buffers, decode, zero)?;
            return all.into_iter().enumerate().try_for_each(|(k, v)| f(k, v));
        }
        let size = self.component_type.size();
        let element = self.components * size;
        let n = N.min(self.components);
        match self.dense {
            Some(span) => {
                let data = region(ctx, buffers, span, self.count, element)?;
                for k in 0..self.count {
                    let bytes = &data[k * span.stride..k * span.stride + element];
                    let mut value = [zero; N];
                    for (c, o) in value.iter_mut().take(n).enumerate() {
                        *o = decode(&bytes[c * size..]);
                    }
                    f(k, value)?;
                }
            }
            None => (0..self.count).try_for_each(|k| f(k, [zero; N]))?,
        }
        Ok(())
    }
}

/// The bytes of `count` elements of `element` bytes at `span`, as one slice that starts at
/// the first element (checked again, so that a mistake here is an error, not a panic).
fn region<'b>(
    ctx: &Ctx,
    buffers: &[&'b [u8]],
    span: Span,
    count: usize,
    element: usize,
) -> Result<&'b [u8], LoadError> {
    let len = match count {
        0 => Some(0),
        _ => (count - 1)
            .checked_mul(span.stride)
            .and_then(|l| l.checked_add(element)),
    };
    buffers
        .get(span.buffer)
        .zip(len)
        .and_then(|(b, len)| b.get(span.offset..span.offset.checked_add(len)?))
        .ok_or_else(|| {
            LoadError::new(
                ctx.path,
                ErrorKind::Invalid,
                format!("buffers[{}]: an accessor reads past its end", span.buffer),
            )
        })
}
