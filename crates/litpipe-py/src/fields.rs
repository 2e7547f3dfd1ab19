//! The classes' plain properties, one line each: [`py_fields!`] writes a getter and a setter per
//! field, and a [`Property`] says how its value crosses between Python and Rust (what the
//! getter returns, and how the setter checks a value, naming the field by its scene-contract
//! key as every other error does).

use crate::convert::{self, Names, ProjectionKind};
use litpipe::glam::Vec3;
use litpipe::{Cull, Encoding, Interpolation, NormalMode, Shading, SpecularModel, Viewer};
use pyo3::prelude::*;

/// What a kind of property's getter returns.
pub trait Property {
    type Out;
}

/// How a field of type `T` is seen from Python.
pub trait Access<T>: Property {
    fn get(value: &T) -> Self::Out;
    /// The value of `obj` for the field `key`, or the error that names `key`.
    fn set(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<T>;
}

/// Three numbers (a position, a colour), returned as a tuple.
pub struct Vector;

impl Property for Vector {
    type Out = (f64, f64, f64);
}

impl Access<Vec3> for Vector {
    fn get(value: &Vec3) -> Self::Out {
        convert::tuple3(*value)
    }
    fn set(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec3> {
        convert::vec3(key, obj)
    }
}

/// A per-axis scale: one number or three.
pub struct Scale;

impl Property for Scale {
    type Out = (f64, f64, f64);
}

impl Access<Vec3> for Scale {
    fn get(value: &Vec3) -> Self::Out {
        convert::tuple3(*value)
    }
    fn set(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec3> {
        convert::scale(key, obj)
    }
}

/// A number.
pub struct Float;

impl Property for Float {
    type Out = f32;
}

impl Access<f32> for Float {
    fn get(value: &f32) -> f32 {
        *value
    }
    fn set(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<f32> {
        convert::float(key, obj)
    }
}

/// A whole number of pixels or samples.
pub struct Count;

impl Property for Count {
    type Out = u32;
}

impl Access<u32> for Count {
    fn get(value: &u32) -> u32 {
        *value
    }
    fn set(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<u32> {
        Ok(convert::integer(key, obj, 0, u32::MAX as i64)? as u32)
    }
}

/// True or False.
pub struct Flag;

impl Property for Flag {
    type Out = bool;
}

impl Access<bool> for Flag {
    fn get(value: &bool) -> bool {
        *value
    }
    fn set(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<bool> {
        convert::boolean(key, obj)
    }
}

/// One of the names of a [`Named`] type (`"phong"`), as the TOML key takes it.
pub struct Name;

/// A type whose values have the contract's names.
pub trait Named: Copy + PartialEq + 'static {
    const NAMES: Names<Self>;
}

impl Property for Name {
    type Out = &'static str;
}

impl<T: Named> Access<T> for Name {
    fn get(value: &T) -> &'static str {
        convert::name_of(*value, T::NAMES)
    }
    fn set(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<T> {
        convert::parse_name(key, obj, T::NAMES)
    }
}

macro_rules! named {
    ($($t:ty => $names:expr),* $(,)?) => {
        $(impl Named for $t {
            const NAMES: Names<Self> = $names;
        })*
    };
}

named! {
    Shading => convert::SHADING,
    Cull => convert::CULL,
    Interpolation => convert::INTERPOLATION,
    SpecularModel => convert::SPECULAR,
    Viewer => convert::VIEWER,
    Encoding => convert::ENCODING,
    NormalMode => convert::NORMALS,
    ProjectionKind => convert::PROJECTION,
}

/// A `#[pymethods]` block of properties, one line per field:
///
/// ```ignore
/// py_fields! { PyCamera {
///     /// The eye position, world space.
///     get_eye, set_eye: Vector(eye) "camera.eye";
/// } }
/// ```
///
/// gives the Python attribute `eye`, whose getter returns `Vector::get(&self.eye)` and whose
/// setter stores `Vector::set("camera.eye", value)?` ([`Access`]) (the field may be a path:
/// `inner.ka`). With `settings in FIELD` before the braces, the setters go through
/// `apply_setting(&mut self.FIELD, KEY, value)` instead, the checks of the TOML `[render]`
/// table. (PyO3 names a property after its functions without `get_` and `set_`; declarative
/// macros cannot make those names, so the line gives them.)
macro_rules! py_fields {
    ($class:ty { $(
        $(#[doc = $doc:literal])*
        $get:ident, $set:ident: $kind:ident($($field:ident).+) $key:literal;
    )* }) => {
        #[pymethods]
        impl $class {
            $(
                $(#[doc = $doc])*
                #[getter]
                fn $get(&self) -> <$crate::fields::$kind as $crate::fields::Property>::Out {
                    <$crate::fields::$kind as $crate::fields::Access<_>>::get(&self.$($field).+)
                }
                #[setter]
                fn $set(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
                    self.$($field).+ = <$crate::fields::$kind as $crate::fields::Access<_>>::set($key, v)?;
                    Ok(())
                }
            )*
        }
    };
    ($class:ty, settings in $settings:ident { $(
        $(#[doc = $doc:literal])*
        $get:ident, $set:ident: $kind:ident($($field:ident).+) $key:literal;
    )* }) => {
        #[pymethods]
        impl $class {
            $(
                $(#[doc = $doc])*
                #[getter]
                fn $get(&self) -> <$crate::fields::$kind as $crate::fields::Property>::Out {
                    <$crate::fields::$kind as $crate::fields::Access<_>>::get(&self.$($field).+)
                }
                #[setter]
                fn $set(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
                    apply_setting(&mut self.$settings, $key, v)
                }
            )*
        }
    };
}
